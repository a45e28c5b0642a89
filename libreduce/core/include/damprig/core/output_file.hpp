// Atomic result files and input checksums, for provenance.
//
// Results are written to a temporary file beside the target and renamed over it only once complete,
// so a failed run never leaves a partial result and a reader never sees one.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

namespace damprig {

// Writes `path` through `write` atomically: a temporary file in the same folder, flushed and
// checked, then renamed. Throws damprig::Error naming the file when anything fails (the temporary
// is removed).
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

// Removes the temporaries .NAME.tmp.<pid>.* in `folder` that processes which no longer exist left
// behind (a run killed during its write). temporary_path_for calls it once per folder and process.
void remove_stale_temporaries(const std::filesystem::path& folder);

// Temporary name beside `path` used for atomic writes (unique per process and call).
std::filesystem::path temporary_path_for(const std::filesystem::path& path);

// Renames a finished temporary file over `path`; throws damprig::Error on failure.
void commit_temporary(const std::filesystem::path& temporary, const std::filesystem::path& path);

// Throws damprig::Error naming `path` when it is not a file to read: "no such file", or "is a
// folder, not a file" (a folder opens as an empty stream, which each reader then described in its
// own misleading terms: no data rows, a missing key, no recordings).
void require_file(const std::filesystem::path& path);

// require_file, and then that the file is a text configuration (TOML), not a binary one given by
// mistake: an HDF5 file (a recording or a result), a MATLAB file, an empty file, or any file with
// NUL bytes are refused naming what they are (the TOML parser would say "invalid utf-8").
void require_config_file(const std::filesystem::path& path);

// SHA-256 of a file's bytes as 64 lower-case hex digits (OpenSSL). Throws damprig::Error if the
// file cannot be read.
std::string sha256_file(const std::filesystem::path& path);

// SHA-256 of a text's bytes, the same hex form (cache keys).
std::string sha256_text(std::string_view text);

// A number as text files carry it: the shortest form that reads back to the same double ("nan"
// for a value that is not finite).
std::string format_number(double value);

}  // namespace damprig
