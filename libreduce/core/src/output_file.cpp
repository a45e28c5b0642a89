#include "damprig/core/output_file.hpp"

#include <openssl/evp.h>
#include <signal.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>

#include "damprig/core/error.hpp"

namespace damprig {

void remove_stale_temporaries(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  std::error_code error;
  for (fs::directory_iterator it(folder.empty() ? fs::path(".") : folder, error), end;
       !error && it != end;
       it.increment(error)) {
    // .NAME.tmp.<pid>.<n>: the writer's process id; a process that no longer exists left it.
    const std::string name = it->path().filename().string();
    const auto tag = name.rfind(".tmp.");
    if (name.empty() || name[0] != '.' || tag == std::string::npos || tag == 0) continue;
    const std::string rest = name.substr(tag + 5);
    const auto dot = rest.find('.');
    if (dot == std::string::npos || dot == 0) continue;
    pid_t pid = 0;
    try {
      pid = static_cast<pid_t>(std::stol(rest.substr(0, dot)));
    } catch (...) {
      continue;
    }
    if (pid > 0 && pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

std::filesystem::path temporary_path_for(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  // Each folder is cleaned once per process: a series of writes into one folder (VTK snapshots)
  // would otherwise scan it once per file.
  {
    static std::mutex mutex;
    static std::set<std::filesystem::path> cleaned;
    const auto folder = path.parent_path();
    const std::lock_guard<std::mutex> lock(mutex);
    if (cleaned.insert(folder).second) remove_stale_temporaries(folder);
  }
  auto name = path.filename().string();
  name = "." + name + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return path.parent_path() / name;
}

void commit_temporary(const std::filesystem::path& temporary, const std::filesystem::path& path) {
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    const std::string why = error.message();
    std::filesystem::remove(temporary, error);
    if (std::filesystem::is_directory(path, error))
      throw Error(detail::message(path.string(), ": is a folder; an output file is expected"));
    throw Error(detail::message(path.string(), ": cannot write the result (", why, ")"));
  }
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write) {
  const auto temporary = temporary_path_for(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw Error(detail::message(path.string(), ": cannot create the output file"));
    }
    try {
      write(out);
    } catch (...) {
      out.close();
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw Error(detail::message(path.string(), ": writing the output failed (disk full?)"));
    }
  }
  commit_temporary(temporary, path);
}

namespace {

std::string hex_digest(EVP_MD_CTX* context) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EVP_DigestFinal_ex(context, digest.data(), &length);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 0xF];
  }
  return hex;
}

}  // namespace

void require_file(const std::filesystem::path& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    throw Error(detail::message(path.string(), ": is a folder, not a file"));
  if (!std::filesystem::exists(path, error))
    throw Error(detail::message(path.string(), ": no such file"));
}

void require_config_file(const std::filesystem::path& path) {
  require_file(path);
  std::ifstream in(path, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::string name = path.string();
  if (head.empty()) throw Error(detail::message(name, ": the file is empty"));
  if (head.rfind("\x89HDF\r\n\x1a\n", 0) == 0) {
    throw Error(detail::message(
        name, ": an HDF5 file (a recording or a result), not a TOML configuration file"));
  }
  if (head.rfind("MATLAB", 0) == 0)
    throw Error(detail::message(name, ": a MATLAB file, not a TOML configuration file"));
  if (head.find('\0') != std::string::npos)
    throw Error(detail::message(name, ": a binary file, not a TOML configuration file"));
}

std::string sha256_file(const std::filesystem::path& path) {
  require_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(detail::message(path.string(), ": cannot open the file to checksum it"));
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> context(EVP_MD_CTX_new(),
                                                                  EVP_MD_CTX_free);
  DAMPRIG_CHECK(context != nullptr, "OpenSSL could not allocate a digest context");
  EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr);
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    const auto got = in.gcount();
    if (got > 0) EVP_DigestUpdate(context.get(), buffer.data(), static_cast<std::size_t>(got));
  }
  if (in.bad()) throw Error(detail::message(path.string(), ": read error while checksumming"));
  return hex_digest(context.get());
}

std::string sha256_text(std::string_view text) {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> context(EVP_MD_CTX_new(),
                                                                  EVP_MD_CTX_free);
  DAMPRIG_CHECK(context != nullptr, "OpenSSL could not allocate a digest context");
  EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr);
  EVP_DigestUpdate(context.get(), text.data(), text.size());
  return hex_digest(context.get());
}

std::string format_number(double value) {
  if (!std::isfinite(value)) return "nan";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

}  // namespace damprig
