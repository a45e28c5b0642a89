// Reads damprig's HDF5 outputs with the HDF5 C API itself, not through damprig's readers, so that
// the CLI tests check the files as any other program would see them.
#pragma once

#include <hdf5.h>

#include <filesystem>
#include <string>
#include <vector>

namespace damprig::testing {

// A dataset as doubles, row-major, and its shape; an unreadable file or dataset fails the test.
std::vector<double> read_dataset(const std::filesystem::path& file,
                                 const std::string& name,
                                 std::vector<hsize_t>& shape);

// A numeric attribute of the object at `object` ("/metadata"); NaN (and a failed test) when
// missing.
double read_number_attribute(const std::filesystem::path& file,
                             const std::string& object,
                             const std::string& name);

// Overwrites a numeric attribute in place (to make a file a reader must refuse).
void write_number_attribute(const std::filesystem::path& file,
                            const std::string& object,
                            const std::string& name,
                            double value);

}  // namespace damprig::testing
