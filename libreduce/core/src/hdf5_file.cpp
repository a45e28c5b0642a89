#include "hdf5_file.hpp"

#include <cmath>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"

namespace damprig::hdf5 {
namespace {

using damprig::detail::message;

// Silences HDF5's automatic error printing; damprig reports errors itself. The thread-safe HDF5
// keeps an error stack per thread: each thread that touches a file silences its own (a once-only
// switch left every other thread of a parallel reduction printing HDF5-DIAG dumps).
void silence_hdf5() {
  thread_local const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

// Throws damprig's message after emptying this thread's HDF5 error stack: the library frees the
// stack's strings only when it is cleared, not when a thread ends (LeakSanitizer saw them).
[[noreturn]] void throw_clean(const std::string& text) {
  H5Eclear2(H5E_DEFAULT);
  throw Error(text);
}

[[noreturn]] void fail(const File& file, const std::string& what) {
  throw_clean(message(file.name(), ": ", what));
}

}  // namespace

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    if (id_ >= 0 && closer_ != nullptr) closer_(id_);
    id_ = other.id_;
    closer_ = other.closer_;
    other.id_ = -1;
  }
  return *this;
}

Handle::~Handle() {
  if (id_ >= 0 && closer_ != nullptr) closer_(id_);
}

File File::open_read_only(const std::filesystem::path& path) {
  silence_hdf5();
  File f;
  f.name_ = path.string();
  require_file(path);
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    throw_clean(message(f.name_, ": not an HDF5 file (or truncated or corrupt)"));
  }
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw_clean(message(f.name_, ": cannot open the HDF5 file (truncated or corrupt?)"));
  f.file_ = Handle(id, H5Fclose);
  return f;
}

File File::create(const std::filesystem::path& path, const std::filesystem::path& shown_as) {
  silence_hdf5();
  File f;
  f.name_ = shown_as.string();
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw_clean(message(f.name_, ": cannot create the HDF5 file"));
  f.file_ = Handle(id, H5Fclose);
  return f;
}

void File::close() {
  if (file_.valid() && H5Fflush(file_.get(), H5F_SCOPE_LOCAL) < 0)
    fail(*this, "flushing the file failed");
  file_ = Handle();
}

bool has_link(hid_t location, const std::string& name) {
  return H5Lexists(location, name.c_str(), H5P_DEFAULT) > 0;
}

Handle open_group(const File& file, hid_t location, const std::string& name) {
  if (!has_link(location, name)) fail(file, "missing group '" + name + "'");
  const hid_t id = H5Gopen2(location, name.c_str(), H5P_DEFAULT);
  if (id < 0) fail(file, "cannot open group '" + name + "'");
  return Handle(id, H5Gclose);
}

Handle create_group(const File& file, hid_t location, const std::string& name) {
  // No modification times in object headers: the same inputs must give byte-identical files.
  Handle properties(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  H5Pset_obj_track_times(properties.get(), 0);
  const hid_t id = H5Gcreate2(location, name.c_str(), H5P_DEFAULT, properties.get(), H5P_DEFAULT);
  if (id < 0) fail(file, "cannot create group '" + name + "'");
  return Handle(id, H5Gclose);
}

void write_attribute(const File& file,
                     hid_t object,
                     const std::string& name,
                     const AttributeValue& value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  if (const double* number = std::get_if<double>(&value)) {
    Handle attribute(
        H5Acreate2(object, name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose);
    if (!attribute.valid() || H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, number) < 0) {
      fail(file, "cannot write attribute '" + name + "'");
    }
    return;
  }
  const std::string& text = std::get<std::string>(value);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), text.empty() ? 1 : text.size());
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle attribute(
      H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  const std::string padded = text.empty() ? std::string(1, '\0') : text;
  if (!attribute.valid() || H5Awrite(attribute.get(), type.get(), padded.data()) < 0) {
    fail(file, "cannot write attribute '" + name + "'");
  }
}

std::map<std::string, AttributeValue> read_attributes(const File& file,
                                                      hid_t object,
                                                      const std::string& what) {
  std::map<std::string, AttributeValue> out;
  H5O_info_t info;  // HDF5 1.10 (Debian 12): H5Oget_info2; 1.12 renamed it H5Oget_info3
  if (H5Oget_info2(object, &info, H5O_INFO_NUM_ATTRS) < 0)
    fail(file, "cannot read the attributes of " + what);
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    Handle attribute(
        H5Aopen_by_idx(object, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose);
    if (!attribute.valid()) fail(file, "cannot open an attribute of " + what);
    const ssize_t name_length = H5Aget_name(attribute.get(), 0, nullptr);
    std::string name(static_cast<std::size_t>(name_length), '\0');
    H5Aget_name(attribute.get(), static_cast<std::size_t>(name_length) + 1, name.data());
    Handle type(H5Aget_type(attribute.get()), H5Tclose);
    const H5T_class_t type_class = H5Tget_class(type.get());
    if (type_class == H5T_FLOAT || type_class == H5T_INTEGER) {
      double value = 0.0;
      if (H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value) < 0)
        fail(file, "cannot read attribute '" + name + "'");
      out[name] = value;
    } else if (type_class == H5T_STRING) {
      if (H5Tis_variable_str(type.get()) > 0) {
        char* text = nullptr;
        Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(memory.get(), H5T_VARIABLE);
        // h5py writes UTF-8 by default: the memory type must carry the file's character set, or
        // HDF5 refuses the conversion.
        H5Tset_cset(memory.get(), H5Tget_cset(type.get()));
        if (H5Aread(attribute.get(), memory.get(), &text) < 0)
          fail(file, "cannot read attribute '" + name + "'");
        out[name] = std::string(text != nullptr ? text : "");
        H5free_memory(text);
      } else {
        const std::size_t size = H5Tget_size(type.get());
        std::string text(size, '\0');
        if (H5Aread(attribute.get(), type.get(), text.data()) < 0)
          fail(file, "cannot read attribute '" + name + "'");
        text.resize(text.find('\0') == std::string::npos ? text.size() : text.find('\0'));
        out[name] = text;
      }
    }
  }
  return out;
}

void write_vector(const File& file,
                  hid_t location,
                  const std::string& name,
                  const std::vector<double>& values) {
  write_array(file, location, name, {values.size()}, values);
}

void write_array(const File& file,
                 hid_t location,
                 const std::string& name,
                 const std::vector<std::size_t>& shape,
                 const std::vector<double>& values) {
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (dims.empty() || count != values.size())
    fail(file, "dataset '" + name + "' does not match its shape");
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  // Chunked and deflated: recordings are long and compress well (raw samples stay float64). A chunk
  // spans whole rows of the trailing dimensions, up to about 64 Ki values.
  Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_obj_track_times(properties.get(), 0);
  if (count > 0) {
    std::vector<hsize_t> chunk = dims;
    hsize_t row = 1;
    for (std::size_t k = 1; k < dims.size(); ++k) row *= dims[k];
    chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 65536 / std::max<hsize_t>(row, 1)));
    H5Pset_chunk(properties.get(), static_cast<int>(chunk.size()), chunk.data());
    H5Pset_shuffle(properties.get());
    H5Pset_deflate(properties.get(), 4);
  }
  Handle dataset(H5Dcreate2(location,
                            name.c_str(),
                            H5T_IEEE_F64LE,
                            space.get(),
                            H5P_DEFAULT,
                            properties.get(),
                            H5P_DEFAULT),
                 H5Dclose);
  if (!dataset.valid() ||
      (count > 0 &&
       H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) <
           0)) {
    fail(file, "cannot write dataset '" + name + "'");
  }
}

std::vector<double> read_array(const File& file,
                               hid_t location,
                               const std::string& name,
                               std::vector<std::size_t>& shape) {
  if (!has_link(location, name)) fail(file, "missing dataset '" + name + "'");
  Handle dataset(H5Dopen2(location, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.valid()) fail(file, "cannot open dataset '" + name + "'");
  Handle space(H5Dget_space(dataset.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0 || rank > 8) fail(file, "dataset '" + name + "' has an unreadable shape");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  shape.assign(dims.begin(), dims.end());
  std::size_t size = 1;
  for (const hsize_t d : dims) size *= static_cast<std::size_t>(d);
  std::vector<double> values(size);
  if (size > 0 &&
      H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
    fail(file, "cannot read dataset '" + name + "' (truncated or corrupt file?)");
  }
  return values;
}

std::vector<double> read_vector(const File& file, hid_t location, const std::string& name) {
  std::vector<std::size_t> shape;
  std::vector<double> values = read_array(file, location, name, shape);
  if (shape.size() != 1) fail(file, "dataset '" + name + "' is not one-dimensional");
  return values;
}

void write_attribute_group(const File& file,
                           hid_t location,
                           const std::string& name,
                           const std::map<std::string, AttributeValue>& values) {
  const auto group = create_group(file, location, name);
  for (const auto& [key, value] : values) write_attribute(file, group.get(), key, value);
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(File&)>& write) {
  const auto temporary = damprig::temporary_path_for(path);
  try {
    auto file = File::create(temporary, path);
    write(file);
    file.close();
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  damprig::commit_temporary(temporary, path);
}

double attribute_number(const std::map<std::string, AttributeValue>& attributes,
                        const std::string& key) {
  const auto found = attributes.find(key);
  return found != attributes.end() && std::holds_alternative<double>(found->second)
             ? std::get<double>(found->second)
             : std::nan("");
}

std::string attribute_text(const std::map<std::string, AttributeValue>& attributes,
                           const std::string& key) {
  const auto found = attributes.find(key);
  return found != attributes.end() && std::holds_alternative<std::string>(found->second)
             ? std::get<std::string>(found->second)
             : std::string();
}

std::vector<std::string> link_names(const File& file, hid_t group, const std::string& what) {
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) fail(file, "cannot list " + what);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t length =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    std::string name(static_cast<std::size_t>(length), '\0');
    H5Lget_name_by_idx(group,
                       ".",
                       H5_INDEX_NAME,
                       H5_ITER_INC,
                       i,
                       name.data(),
                       static_cast<std::size_t>(length) + 1,
                       H5P_DEFAULT);
    names.push_back(name);
  }
  return names;
}

}  // namespace damprig::hdf5
