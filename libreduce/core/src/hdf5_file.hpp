// Private to the project: a small RAII layer over the HDF5 C API, shared by rig and dem (hid_t
// never leaves their src/ folders; this header is not installed).
//
// Every failure throws damprig::Error naming the file and the object; HDF5's own error stack
// printing is switched off while damprig works.
#pragma once

#include <hdf5.h>

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace damprig::hdf5 {

using AttributeValue = std::variant<double, std::string>;

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept;
  ~Handle();
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

// An HDF5 file opened read-only or created (truncating); `path` is kept for messages.
class File {
 public:
  static File open_read_only(const std::filesystem::path& path);
  static File create(const std::filesystem::path& path, const std::filesystem::path& shown_as);
  hid_t root() const { return file_.get(); }
  const std::string& name() const { return name_; }
  void close();

 private:
  Handle file_;
  std::string name_;
};

bool has_link(hid_t location, const std::string& name);
Handle open_group(const File& file, hid_t location, const std::string& name);
Handle create_group(const File& file, hid_t location, const std::string& name);

void write_attribute(const File& file,
                     hid_t object,
                     const std::string& name,
                     const AttributeValue& value);
std::map<std::string, AttributeValue> read_attributes(const File& file,
                                                      hid_t object,
                                                      const std::string& what);

void write_vector(const File& file,
                  hid_t location,
                  const std::string& name,
                  const std::vector<double>& values);
// A row-major array of `shape` (values.size() must be the product).
void write_array(const File& file,
                 hid_t location,
                 const std::string& name,
                 const std::vector<std::size_t>& shape,
                 const std::vector<double>& values);
std::vector<double> read_vector(const File& file, hid_t location, const std::string& name);
// Any numeric dataset, row-major, with its shape.
std::vector<double> read_array(const File& file,
                               hid_t location,
                               const std::string& name,
                               std::vector<std::size_t>& shape);

// A group `name` under `location` holding one attribute per entry.
void write_attribute_group(const File& file,
                           hid_t location,
                           const std::string& name,
                           const std::map<std::string, AttributeValue>& values);

// Creates `path` through a temporary file beside it, renamed over it once `write` has returned and
// the file is flushed; on any failure the temporary is removed and the error passed on.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(File&)>& write);

// A numeric attribute of a read-back set (NaN when missing or text), a text one ("" otherwise).
double attribute_number(const std::map<std::string, AttributeValue>& attributes,
                        const std::string& key);
std::string attribute_text(const std::map<std::string, AttributeValue>& attributes,
                           const std::string& key);

// Names of the links directly under a group, in creation-independent (name) order.
std::vector<std::string> link_names(const File& file, hid_t group, const std::string& what);

}  // namespace damprig::hdf5
