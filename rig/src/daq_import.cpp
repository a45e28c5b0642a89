#include "damprig/rig/daq_import.hpp"

#include <hdf5.h>
#include <matio.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"
#include "damprig/core/version.hpp"
#include "damprig/reduce/signal_table.hpp"

namespace damprig::rig {
namespace {

using damprig::detail::message;

struct KnownChannel {
  const char* name;
  const char* quantity;
  const char* unit;
};
constexpr KnownChannel kKnown[] = {{"strain", "bridge_voltage", "V"},
                                   {"strain2", "bridge_voltage", "V"},
                                   {"tacho", "tacho_voltage", "V"},
                                   {"speed", "rotation_speed", "rev/s"},
                                   {"acceleration", "acceleration", "m/s^2"}};

// Each channel once: a second 'strain' could not be written (HDF5's "cannot write dataset").
void check_channel_names(const std::filesystem::path& file,
                         const std::vector<ChannelSpec>& channels) {
  for (std::size_t a = 0; a < channels.size(); ++a) {
    for (std::size_t b = a + 1; b < channels.size(); ++b) {
      if (channels[a].name == channels[b].name) {
        throw Error(message(
            file.string(), ": channel '", channels[a].name, "' is given twice (--channel)"));
      }
    }
  }
}

// The factor from `unit` to a known channel's unit: DAQs export bridges in mV and tachos as rpm,
// while a recording holds V and rev/s (damprig reduce refuses other units). 0: no conversion known.
double factor_to(const std::string& unit, const std::string& known) {
  if (unit == known) return 1.0;
  if (known == "V") {
    if (unit == "mV") return 1e-3;
    if (unit == "uV" || unit == "\u00b5V") return 1e-6;
    if (unit == "kV") return 1e3;
  }
  if (known == "rev/s" && (unit == "rpm" || unit == "rev/min")) return 1.0 / 60.0;
  // An accelerometer's standard gravity (ISO 80000-3).
  if (known == "m/s^2" && (unit == "g" || unit == "g0")) return 9.80665;
  return 0.0;
}

Channel channel_of(const std::filesystem::path& file,
                   const ChannelSpec& spec,
                   std::vector<double> samples) {
  Channel c;
  c.name = spec.name;
  c.unit = spec.unit;
  for (const KnownChannel& known : kKnown) {
    if (spec.name == known.name) {
      c.quantity = known.quantity;
      if (c.unit.empty()) c.unit = known.unit;
      const double factor = factor_to(c.unit, known.unit);
      if (factor == 0.0) {
        throw Error(message(file.string(),
                            ": channel '",
                            spec.name,
                            "' is a ",
                            known.quantity,
                            " in ",
                            known.unit,
                            "; its unit '",
                            c.unit,
                            "' cannot be converted to it"));
      }
      if (factor != 1.0) {
        for (double& v : samples) v *= factor;
        c.unit = known.unit;
      }
    }
  }
  if (c.unit.empty()) {
    throw Error(message(file.string(),
                        ": the unit of channel '",
                        spec.name,
                        "' is unknown; give it as ",
                        spec.name,
                        "=",
                        spec.column,
                        ":UNIT"));
  }
  c.samples = std::move(samples);
  return c;
}

// A key named with an SI unit (radius_m, fill_mass_kg, nominal_rotation_speed_rev_s) holds a
// number.
bool names_a_unit(const std::string& key) {
  for (const char* suffix :
       {"_m", "_kg", "_s", "_hz", "_rev_s", "_pa", "_kg_m3", "_j", "_v", "_n", "_rad_s"}) {
    const std::string_view end(suffix);
    if (key.size() > end.size() && key.compare(key.size() - end.size(), end.size(), end) == 0)
      return true;
  }
  return false;
}

// Metadata key=value (numbers stored as numbers), the start time, and the provenance of the import.
// The recording is checked here rather than at its first reduction: a key given twice, a key
// with a unit that is not a finite number (radius_m=abc, radius_m=nan), a negative radius, size,
// fill mass or speed.
void finish_import(Recording& r,
                   const std::filesystem::path& file,
                   const std::vector<std::string>& metadata_assignments) {
  for (const std::string& assignment : metadata_assignments) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw Error(message(file.string(), ": metadata '", assignment, "' is not key=value"));
    }
    const std::string key = assignment.substr(0, equals), value = assignment.substr(equals + 1);
    if (r.metadata.count(key) != 0)
      throw Error(message(file.string(), ": metadata '", key, "' is given twice"));
    double number = 0.0;
    const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), number);
    const bool is_number = ec == std::errc() && ptr == value.data() + value.size();
    if (names_a_unit(key) && !(is_number && std::isfinite(number))) {
      throw Error(message(file.string(),
                          ": metadata ",
                          key,
                          " = '",
                          value,
                          "' must be a finite number (SI units)"));
    }
    const bool magnitude = key == "radius_m" || key == "ball_diameter_m" ||
                           key == "cavity_depth_m" || key == "cavity_diameter_m" ||
                           key == "fill_mass_kg" || key == "nominal_rotation_speed_rev_s";
    if (is_number && magnitude && number < 0.0) {
      throw Error(
          message(file.string(), ": metadata ", key, " = ", number, " must not be negative"));
    }
    if (is_number) {
      r.metadata[key] = number;
    } else {
      r.metadata[key] = value;
    }
  }
  r.start_time = r.text("start_time", "");
  r.metadata.erase("start_time");
  r.provenance = {{"tool", std::string("damprig import")},
                  {"version", std::string(damprig::version())},
                  {"commit", std::string(damprig::git_commit())},
                  {"source", file.string()},
                  {"source_sha256", damprig::sha256_file(file)}};
}

// The matio handle and the variables read from it, freed on every path.
struct MatFile {
  mat_t* file = nullptr;
  std::vector<matvar_t*> variables;
  ~MatFile() {
    for (matvar_t* v : variables) Mat_VarFree(v);
    if (file != nullptr) Mat_Close(file);
  }
};

const char* class_name(matio_classes c) {
  switch (c) {
    case MAT_C_DOUBLE:
      return "double";
    case MAT_C_SINGLE:
      return "single";
    case MAT_C_INT8:
      return "int8";
    case MAT_C_UINT8:
      return "uint8";
    case MAT_C_INT16:
      return "int16";
    case MAT_C_UINT16:
      return "uint16";
    case MAT_C_INT32:
      return "int32";
    case MAT_C_UINT32:
      return "uint32";
    case MAT_C_INT64:
      return "int64";
    case MAT_C_UINT64:
      return "uint64";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_CELL:
      return "cell";
    case MAT_C_CHAR:
      return "char";
    default:
      return "other";
  }
}

std::string dimensions(const matvar_t* v) {
  std::string out;
  for (int k = 0; k < v->rank; ++k) out += (k ? " x " : "") + std::to_string(v->dims[k]);
  return out;
}

// The file's variables with their classes and sizes, for a message: "a (double 1 x 400), s
// (struct 1 x 1)".
std::string variable_list(MatFile& mat) {
  std::string out;
  Mat_Rewind(mat.file);
  for (matvar_t* v = Mat_VarReadNextInfo(mat.file); v != nullptr;
       v = Mat_VarReadNextInfo(mat.file)) {
    out += (out.empty() ? "" : ", ") + std::string(v->name ? v->name : "?") + " (" +
           class_name(v->class_type) + " " + dimensions(v) + ")";
    Mat_VarFree(v);
  }
  return out.empty() ? "none" : out;
}

std::string field_list(matvar_t* v) {
  std::string out;
  const unsigned count = Mat_VarGetNumberOfFields(v);
  char* const* names = Mat_VarGetStructFieldnames(v);
  for (unsigned k = 0; k < count && names != nullptr; ++k)
    out += (k ? ", " : "") + std::string(names[k] ? names[k] : "?");
  return out.empty() ? "none" : out;
}

// A MATLAB v5 file is a 128-byte header and data elements, each an 8-byte tag (type, byte count)
// and its bytes: one that runs past the file's end (a truncated file, which matio reads as zeros)
// or an array whose dimensions are negative is refused, naming the element. A zero-byte file says
// so. Other files (v7.3 is HDF5) are left to matio.
void check_mat_structure(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw Error(message(path.string(), ": the file is empty (0 bytes)"));
  if (bytes.size() < 128 || std::string(bytes.data(), 6) != "MATLAB") return;
  if (std::string(bytes.data(), std::min<std::size_t>(bytes.size(), 19)).find("MATLAB 5.0") != 0)
    return;
  // The endian indicator: "IM" read byte by byte in a file written little-endian.
  const bool little = bytes[126] == 'I' && bytes[127] == 'M';
  const auto u32 = [&](std::size_t from) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + from, 4);
    return little ? v : __builtin_bswap32(v);
  };
  std::size_t at = 128;
  for (int element = 1; at + 8 <= bytes.size(); ++element) {
    const std::uint32_t type = u32(at);
    const std::uint32_t size = u32(at + 4);
    // A small data element packs type and size in the tag's first four bytes.
    if ((type >> 16) != 0) {
      at += 8;
      continue;
    }
    const std::size_t end = at + 8 + size;
    if (end > bytes.size()) {
      throw Error(message(path.string(),
                          ": data element ",
                          element,
                          " (at byte ",
                          at,
                          ") needs ",
                          size,
                          " bytes but the file ends after ",
                          bytes.size() - at - 8,
                          ": the file is truncated"));
    }
    // miMATRIX (14): array flags, then the dimensions (int32) as a sub-element.
    if (type == 14 && size >= 24 && u32(at + 8 + 16) == 5) {
      const std::uint32_t dims_bytes = u32(at + 8 + 20);
      double elements = 1.0;
      for (std::uint32_t k = 0; k + 4 <= dims_bytes && at + 8 + 24 + k + 4 <= end; k += 4) {
        const auto d = static_cast<std::int32_t>(u32(at + 8 + 24 + k));
        elements *= d;
        if (d < 0 || elements > static_cast<double>(size)) {
          throw Error(message(path.string(),
                              ": data element ",
                              element,
                              " (at byte ",
                              at,
                              ") claims a dimension of ",
                              d,
                              (d < 0 ? "" : ", more elements than its bytes hold"),
                              ": the file is damaged"));
        }
      }
    }
    at = end + ((8 - end % 8) % 8);  // elements are 8-byte aligned (compressed ones are not)
    if (type == 15) at = end;        // miCOMPRESSED
  }
}

// One step of a variable path: a name, and an index in () (a struct array's element, or at the
// end a matrix's row) or in {} (a cell's element), 1-based, linear or (row, column).
struct PathStep {
  std::string name;
  char bracket = 0;  // 0, '(' or '{'
  std::vector<long> index;
};

// "Fe.Out.Acc(2)", "s(2).acc", "xData{3,2}" into its steps; throws naming the file for a path that
// is not one.
std::vector<PathStep> parse_variable_path(const std::filesystem::path& source,
                                          const std::string& path) {
  const auto refuse = [&] {
    return Error(message(source.string(),
                         ": variable '",
                         path,
                         "' is not a path of names with 1-based indices: name, struct.field, "
                         "matrix(K), struct(K).field, cell{K} or cell{I,J}"));
  };
  std::vector<PathStep> steps;
  std::size_t at = 0;
  while (at <= path.size()) {
    PathStep step;
    const std::size_t end = path.find_first_of(".({", at);
    step.name = path.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (step.name.empty()) throw refuse();
    at = end == std::string::npos ? path.size() : end;
    if (at < path.size() && (path[at] == '(' || path[at] == '{')) {
      step.bracket = path[at];
      const char close = step.bracket == '(' ? ')' : '}';
      const std::size_t stop = path.find(close, at);
      if (stop == std::string::npos) throw refuse();
      std::string inside = path.substr(at + 1, stop - at - 1);
      for (std::size_t from = 0; from <= inside.size();) {
        const std::size_t comma = std::min(inside.find(',', from), inside.size());
        long k = 0;
        const auto [ptr, ec] = std::from_chars(inside.data() + from, inside.data() + comma, k);
        if (ec != std::errc() || ptr != inside.data() + comma || k < 1) throw refuse();
        step.index.push_back(k);
        from = comma + 1;
      }
      if (step.index.size() > 2) throw refuse();
      at = stop + 1;
    }
    steps.push_back(step);
    if (at == path.size()) break;
    if (path[at] != '.') throw refuse();
    ++at;
  }
  return steps;
}

std::size_t element_count(const matvar_t* v) {
  std::size_t count = 1;
  for (int k = 0; k < v->rank; ++k) count *= v->dims[k];
  return count;
}

// The 0-based linear (column-major) element of v that a 1-based index names; throws naming the
// file and the path when it lies outside v.
std::size_t element_of(const std::filesystem::path& source,
                       const std::string& path,
                       const matvar_t* v,
                       const std::vector<long>& index) {
  const std::size_t count = element_count(v);
  std::size_t linear = 0;
  bool inside = true;
  if (index.size() == 1) {
    linear = static_cast<std::size_t>(index[0] - 1);
    inside = linear < count;
  } else {
    const std::size_t rows = v->rank > 0 ? v->dims[0] : 0;
    const std::size_t columns = v->rank > 1 ? count / std::max<std::size_t>(rows, 1) : 1;
    const auto i = static_cast<std::size_t>(index[0] - 1),
               j = static_cast<std::size_t>(index[1] - 1);
    inside = i < rows && j < columns;
    linear = i + rows * j;
  }
  if (!inside) {
    throw Error(message(source.string(),
                        ": variable '",
                        path,
                        "': the index lies outside its ",
                        class_name(v->class_type),
                        " of ",
                        dimensions(v)));
  }
  return linear;
}

// The MATLAB_class attribute of a v7.3 file's object, however its string is padded ("" when it
// has none).
std::string hdf5_matlab_class(hid_t object) {
  std::string matlab_class;
  if (H5Aexists(object, "MATLAB_class") <= 0) return matlab_class;
  const hid_t attribute = H5Aopen(object, "MATLAB_class", H5P_DEFAULT);
  const hid_t type = H5Aget_type(attribute);
  if (H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) <= 0) {
    std::vector<char> text(H5Tget_size(type) + 1, '\0');
    if (H5Aread(attribute, type, text.data()) >= 0) matlab_class = text.data();
    while (!matlab_class.empty() && matlab_class.back() == ' ') matlab_class.pop_back();
  }
  H5Tclose(type);
  H5Aclose(attribute);
  return matlab_class;
}

// A v7.3 file's variables listed by HDF5 itself (where matio cannot classify them): a dataset as
// "name  class rows x columns" in MATLAB's dimensions, a group as a struct with its fields.
void list_hdf5_group(hid_t group, int depth, std::vector<std::string>& out) {
  std::vector<std::string> names;
  H5L_iterate_t collect = [](hid_t, const char* name, const auto*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->push_back(name);
    return 0;
  };
  H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names);
  const std::string indent(static_cast<std::size_t>(2 * depth), ' ');
  for (const std::string& name : names) {
    if (name.starts_with("#")) continue;  // MATLAB's #refs# and #subsystem#
    if (const hid_t dataset = H5Dopen2(group, name.c_str(), H5P_DEFAULT); dataset >= 0) {
      const hid_t space = H5Dget_space(dataset);
      hsize_t dims[2] = {0, 0};
      const bool matrix = H5Sget_simple_extent_ndims(space) == 2 &&
                          H5Sget_simple_extent_dims(space, dims, nullptr) == 2;
      const std::string matlab_class = hdf5_matlab_class(dataset);
      out.push_back(indent + name + "  " + (matlab_class.empty() ? "other" : matlab_class) +
                    (matrix ? message(" ", dims[1], " x ", dims[0]) : std::string()));
      H5Sclose(space);
      H5Dclose(dataset);
    } else if (const hid_t inner = H5Gopen2(group, name.c_str(), H5P_DEFAULT); inner >= 0) {
      out.push_back(indent + name + "  struct");
      list_hdf5_group(inner, depth + 1, out);
      H5Gclose(inner);
    }
  }
}

// A variable of a v7.3 file read by HDF5 itself, for a plain path of names ("a", "a.b.c") that
// matio cannot read: h5py writes MATLAB_class attributes null-padded where MATLAB terminates them,
// and matio then sees no class. The dataset becomes a double matvar of MATLAB's dimensions (the
// reverse of HDF5's), owned by `mat`; nullptr when the path is no numeric dataset.
matvar_t* hdf5_numeric_dataset(MatFile& mat,
                               const std::filesystem::path& source,
                               const std::vector<PathStep>& steps) {
  std::string location;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (steps[k].bracket != 0 && (steps[k].bracket != '(' || k + 1 != steps.size())) return nullptr;
    location += "/" + steps[k].name;
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen(source.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return nullptr;
  matvar_t* out = nullptr;
  if (H5Lexists(file, location.c_str(), H5P_DEFAULT) > 0) {
    const hid_t dataset = H5Dopen2(file, location.c_str(), H5P_DEFAULT);
    // An empty array is stored as its dimensions, marked MATLAB_empty: no samples.
    if (dataset >= 0 && H5Aexists(dataset, "MATLAB_empty") > 0) {
      H5Dclose(dataset);
    } else if (dataset >= 0) {
      const std::string matlab_class = hdf5_matlab_class(dataset);
      static const char* const numeric[] = {"double",
                                            "single",
                                            "int8",
                                            "uint8",
                                            "int16",
                                            "uint16",
                                            "int32",
                                            "uint32",
                                            "int64",
                                            "uint64"};
      const bool is_numeric =
          std::find(std::begin(numeric), std::end(numeric), matlab_class) != std::end(numeric);
      const hid_t space = H5Dget_space(dataset);
      hsize_t dims[2] = {0, 0};
      if (is_numeric && H5Sget_simple_extent_ndims(space) == 2 &&
          H5Sget_simple_extent_dims(space, dims, nullptr) == 2) {
        std::vector<double> values(static_cast<std::size_t>(dims[0] * dims[1]));
        if (H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >=
            0) {
          std::size_t matlab_dims[2] = {static_cast<std::size_t>(dims[1]),
                                        static_cast<std::size_t>(dims[0])};
          out = Mat_VarCreate(steps.back().name.c_str(),
                              MAT_C_DOUBLE,
                              MAT_T_DOUBLE,
                              2,
                              matlab_dims,
                              values.data(),
                              0);
          if (out != nullptr) mat.variables.push_back(out);
        }
      }
      H5Sclose(space);
      H5Dclose(dataset);
    }
  }
  H5Fclose(file);
  return out;
}

// The samples of a resolved numeric variable v as doubles; `index` selects a matrix's row (or
// column along its shorter side), 1-based, 0 for a vector.
std::vector<double> numeric_samples(const std::filesystem::path& source,
                                    const std::string& path,
                                    const matvar_t* v,
                                    long index,
                                    std::size_t min_samples);

// The samples of `path` ("a.b.c", "a.b(2)", "s(2).acc", "c{3,2}") as doubles.
std::vector<double> mat_samples(MatFile& mat,
                                const std::filesystem::path& source,
                                const std::string& path,
                                std::size_t min_samples = reduce::kMinimumSamples) {
  const std::vector<PathStep> steps = parse_variable_path(source, path);
  // What matio cannot classify in a v7.3 file (null-padded class attributes) is read by HDF5.
  const auto by_hdf5 = [&]() -> std::optional<std::vector<double>> {
    if (Mat_GetVersion(mat.file) != MAT_FT_MAT73) return std::nullopt;
    const matvar_t* v = hdf5_numeric_dataset(mat, source, steps);
    if (v == nullptr) return std::nullopt;
    const long row = steps.back().bracket == '(' ? steps.back().index.front() : 0;
    return numeric_samples(source, path, v, row, min_samples);
  };
  Mat_Rewind(mat.file);
  matvar_t* v = Mat_VarRead(mat.file, steps.front().name.c_str());
  if (v == nullptr) {
    if (auto samples = by_hdf5()) return *samples;
    throw Error(message(source.string(),
                        ": no variable '",
                        steps.front().name,
                        "' (the file holds: ",
                        variable_list(mat),
                        ")"));
  }
  mat.variables.push_back(v);
  // The steps as operations on the value reached so far: a field, then its index if any.
  long index = 0;  // 1-based row or column of the matrix at the end; 0: a vector
  std::string walked = steps.front().name;
  std::size_t element = 0;  // the struct array's element selected by (K)
  bool element_selected = false;
  const auto refuse = [&](const std::string& why) {
    return Error(message(source.string(), ": variable '", path, "': ", why));
  };
  if (v->class_type == MAT_C_EMPTY ||
      (v->class_type != MAT_C_CELL && v->class_type != MAT_C_STRUCT && v->data == nullptr)) {
    if (auto samples = by_hdf5()) return *samples;
  }
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const PathStep& step = steps[k];
    if (k > 0) {
      if (v->class_type != MAT_C_STRUCT) {
        throw refuse(message("'", walked, "' is a ", class_name(v->class_type), ", not a struct"));
      }
      if (!element_selected && element_count(v) > 1) {
        throw refuse(message("'",
                             walked,
                             "' is a ",
                             dimensions(v),
                             " struct array: select an element as ",
                             walked,
                             "(K).",
                             step.name));
      }
      matvar_t* field = Mat_VarGetStructFieldByName(v, step.name.c_str(), element);
      if (field == nullptr) {
        throw refuse(message("no field '", step.name, "' (its fields: ", field_list(v), ")"));
      }
      v = field;
      element = 0;
      element_selected = false;
      walked += "." + step.name;
    }
    const bool last = k + 1 == steps.size();
    const std::string indexed =
        step.bracket == 0 ? std::string()
                          : message(std::string(1, step.bracket),
                                    step.index.front(),
                                    step.index.size() > 1 ? message(",", step.index.back()) : "",
                                    step.bracket == '(' ? ")" : "}");
    if (step.bracket == '{') {
      if (v->class_type != MAT_C_CELL) {
        throw refuse(message("'",
                             walked,
                             "' is a ",
                             class_name(v->class_type),
                             ", not a cell array ({} indexes cells)"));
      }
      matvar_t* cell = Mat_VarGetCell(v, static_cast<int>(element_of(source, path, v, step.index)));
      if (cell == nullptr) throw refuse(message("the cell ", walked, indexed, " is empty"));
      v = cell;
    } else if (step.bracket == '(' && v->class_type == MAT_C_STRUCT) {
      if (last) throw refuse(message("name a field of the struct (", field_list(v), ")"));
      element = element_of(source, path, v, step.index);
      element_selected = true;
    } else if (step.bracket == '(') {
      if (!last || step.index.size() != 1)
        throw refuse("a row is selected as NAME(K), K = 1, 2, ..., at the path's end");
      index = step.index.front();
    }
    walked += indexed;
  }
  if (v->class_type == MAT_C_STRUCT || v->class_type == MAT_C_CELL) {
    throw refuse(message("'",
                         walked,
                         "' is a ",
                         dimensions(v),
                         " ",
                         class_name(v->class_type),
                         v->class_type == MAT_C_CELL ? ": select a cell as NAME{K} or NAME{I,J}"
                                                     : ": name one of its fields"));
  }
  if ((v->class_type == MAT_C_EMPTY || v->data == nullptr) && steps.size() > 1) {
    if (auto samples = by_hdf5()) return *samples;
  }
  return numeric_samples(source, path, v, index, min_samples);
}

std::vector<double> numeric_samples(const std::filesystem::path& source,
                                    const std::string& path,
                                    const matvar_t* v,
                                    long index,
                                    std::size_t min_samples) {
  if (v->isComplex || v->rank != 2 || v->data == nullptr) {
    throw Error(message(source.string(), ": variable '", path, "' is not a real vector or matrix"));
  }
  const std::size_t rows = v->dims[0], columns = v->dims[1];
  const bool vector = rows == 1 || columns == 1;
  const std::size_t channels = vector ? 1 : std::min(rows, columns);
  const std::size_t length = vector ? rows * columns : std::max(rows, columns);
  if (index == 0 && !vector) {
    throw Error(message(source.string(),
                        ": variable '",
                        path,
                        "' is a ",
                        rows,
                        " x ",
                        columns,
                        " matrix: select a row as ",
                        path,
                        "(K)"));
  }
  if (index > static_cast<long>(channels)) {
    throw Error(
        message(source.string(), ": variable '", path, "' has ", channels, " row(s), not ", index));
  }
  const std::size_t channel = index == 0 ? 0 : static_cast<std::size_t>(index - 1);
  // MATLAB stores column-major: element (i, j) at i + rows j.
  const auto at = [&](std::size_t k) {
    if (vector) return k;
    return rows < columns ? channel + rows * k : k + rows * channel;
  };
  std::vector<double> out(length);
  const auto copy = [&](const auto* data) {
    for (std::size_t k = 0; k < length; ++k) out[k] = static_cast<double>(data[at(k)]);
  };
  switch (v->class_type) {
    case MAT_C_DOUBLE:
      copy(static_cast<const double*>(v->data));
      break;
    case MAT_C_SINGLE:
      copy(static_cast<const float*>(v->data));
      break;
    case MAT_C_INT16:
      copy(static_cast<const std::int16_t*>(v->data));
      break;
    case MAT_C_INT32:
      copy(static_cast<const std::int32_t*>(v->data));
      break;
    case MAT_C_UINT16:
      copy(static_cast<const std::uint16_t*>(v->data));
      break;
    case MAT_C_INT8:
      copy(static_cast<const std::int8_t*>(v->data));
      break;
    case MAT_C_UINT8:
      copy(static_cast<const std::uint8_t*>(v->data));
      break;
    case MAT_C_UINT32:
      copy(static_cast<const std::uint32_t*>(v->data));
      break;
    case MAT_C_INT64:
      copy(static_cast<const std::int64_t*>(v->data));
      break;
    case MAT_C_UINT64:
      copy(static_cast<const std::uint64_t*>(v->data));
      break;
    default:
      throw Error(message(source.string(),
                          ": variable '",
                          path,
                          "' is ",
                          class_name(v->class_type),
                          " data, not double, single or integer samples"));
  }
  if (length < min_samples) {
    throw Error(message(source.string(),
                        ": variable '",
                        path,
                        "' has ",
                        length,
                        " samples; at least ",
                        min_samples,
                        " are needed"));
  }
  for (std::size_t k = 0; k < length; ++k) {
    if (!std::isfinite(out[k]))
      throw Error(message(source.string(), ": variable '", path, "' sample ", k, " is not finite"));
  }
  return out;
}

// A scalar variable (`fs`, `RPM`): one finite, positive number.
double mat_scalar(MatFile& mat,
                  const std::filesystem::path& source,
                  const std::string& path,
                  const char* what) {
  const std::vector<double> v = mat_samples(mat, source, path, 1);
  if (v.size() != 1 || !(v.front() > 0.0)) {
    throw Error(message(source.string(),
                        ": variable '",
                        path,
                        "' (",
                        what,
                        ") must be one positive number; it holds ",
                        v.size(),
                        v.size() == 1 ? message(" of ", v.front()) : std::string(" numbers")));
  }
  return v.front();
}

// Cells of a cell array listed one by one; the rest are counted.
constexpr std::size_t kListedCells = 24;

// One line per variable, and per field of a struct (of its first element), indented by depth.
void list_variable(matvar_t* v, const std::string& name, int depth, std::vector<std::string>& out) {
  std::string line(static_cast<std::size_t>(2 * depth), ' ');
  line += name + "  " + class_name(v->class_type) + " " + dimensions(v);
  if (v->class_type == MAT_C_STRUCT) {
    if (element_count(v) > 1) line += " (struct array: the fields of its first element)";
    out.push_back(line);
    const unsigned fields = Mat_VarGetNumberOfFields(v);
    char* const* names = Mat_VarGetStructFieldnames(v);
    for (unsigned k = 0; k < fields && names != nullptr; ++k) {
      matvar_t* field = Mat_VarGetStructFieldByIndex(v, k, 0);
      if (field != nullptr) list_variable(field, names[k] ? names[k] : "?", depth + 1, out);
    }
    return;
  }
  out.push_back(line);
  if (v->class_type == MAT_C_CELL) {
    // Each cell as NAME{I,J}, the first kListedCells of them.
    const std::size_t count = element_count(v), rows = v->rank > 0 ? v->dims[0] : 1;
    for (std::size_t e = 0; e < count && e < kListedCells; ++e) {
      matvar_t* cell = Mat_VarGetCell(v, static_cast<int>(e));
      if (cell == nullptr) continue;
      list_variable(cell, message(name, "{", e % rows + 1, ",", e / rows + 1, "}"), depth + 1, out);
    }
    if (count > kListedCells) {
      out.push_back(message(std::string(static_cast<std::size_t>(2 * depth + 2), ' '),
                            "... ",
                            count - kListedCells,
                            " more cells"));
    }
  }
}

// Opens `path` into `mat` after the checks of its structure; throws damprig::Error naming the file.
void open_mat_file(MatFile& mat, const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw Error(message(path.string(), ": no such file"));
  check_mat_structure(path);
  // HDF5 (a v7.3 file) prints its error stack for a damaged file; the messages here say it.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  mat.file = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (mat.file == nullptr)
    throw Error(message(path.string(), ": not a MATLAB file matio can read (v4, v5 or v7.3)"));
}

}  // namespace

std::vector<std::string> list_mat_variables(const std::filesystem::path& path) {
  MatFile mat;
  open_mat_file(mat, path);
  std::vector<std::string> names, out;
  bool unclassified = false;  // a variable matio sees no class of
  Mat_Rewind(mat.file);
  for (matvar_t* info = Mat_VarReadNextInfo(mat.file); info != nullptr;
       info = Mat_VarReadNextInfo(mat.file)) {
    names.push_back(info->name ? info->name : "?");
    unclassified = unclassified || info->class_type == MAT_C_EMPTY;
    Mat_VarFree(info);
  }
  // A v7.3 file whose variables matio cannot classify is listed by HDF5.
  if (Mat_GetVersion(mat.file) == MAT_FT_MAT73 && (names.empty() || unclassified)) {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file >= 0) {
      list_hdf5_group(file, 0, out);
      H5Fclose(file);
      return out;
    }
  }
  for (const std::string& name : names) {
    // The whole variable, read by name: a struct's fields come with it.
    Mat_Rewind(mat.file);
    matvar_t* v = Mat_VarRead(mat.file, name.c_str());
    if (v == nullptr) {
      out.push_back(name + "  (unreadable)");
      continue;
    }
    mat.variables.push_back(v);
    list_variable(v, name, 0, out);
  }
  return out;
}

Recording import_mat_file(const std::filesystem::path& path,
                          const std::vector<ChannelSpec>& channels,
                          std::optional<double> sample_rate_hz,
                          const std::string& time_variable,
                          const std::vector<std::string>& metadata_assignments,
                          const MatScalarVariables& scalars) {
  if (channels.empty())
    throw Error(message(path.string(), ": no channels given (--channel strain=VARIABLE)"));
  check_channel_names(path, channels);
  MatFile mat;
  open_mat_file(mat, path);
  Recording r;
  r.source = path;
  std::size_t time_samples = 0;
  if (!time_variable.empty()) {
    const std::vector<double> t = mat_samples(mat, path, time_variable);
    if (t.size() < 2)
      throw Error(message(
          path.string(), ": time variable '", time_variable, "' has fewer than two samples"));
    time_samples = t.size();
    const double step = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
    for (std::size_t k = 1; k < t.size(); ++k) {
      if (!(std::abs(t[k] - t[k - 1] - step) <= 0.01 * std::abs(step)) || !(step > 0.0)) {
        throw Error(message(path.string(),
                            ": time variable '",
                            time_variable,
                            "': uneven sampling at sample ",
                            k,
                            " (step ",
                            t[k] - t[k - 1],
                            " s against a mean of ",
                            step,
                            " s)"));
      }
    }
    r.sample_rate_hz = 1.0 / step;
    if (sample_rate_hz && std::abs(*sample_rate_hz - r.sample_rate_hz) > 0.01 * r.sample_rate_hz) {
      throw Error(message(path.string(),
                          ": --sample-rate-hz ",
                          *sample_rate_hz,
                          " disagrees with the time variable's ",
                          r.sample_rate_hz,
                          " Hz"));
    }
  }
  if (!scalars.sample_rate.empty()) {
    if (!time_variable.empty()) {
      throw Error(message(path.string(),
                          ": give the time variable (--time) or the sample-rate variable "
                          "(--sample-rate-var), not both"));
    }
    r.sample_rate_hz = mat_scalar(mat, path, scalars.sample_rate, "the sample rate [Hz]");
    if (sample_rate_hz && std::abs(*sample_rate_hz - r.sample_rate_hz) > 0.01 * r.sample_rate_hz) {
      throw Error(message(path.string(),
                          ": --sample-rate-hz ",
                          *sample_rate_hz,
                          " disagrees with variable '",
                          scalars.sample_rate,
                          "' (",
                          r.sample_rate_hz,
                          " Hz)"));
    }
  }
  std::vector<std::string> assignments = metadata_assignments;
  if (!scalars.speed.empty()) {
    std::string name = scalars.speed;
    double scale = 1.0;
    if (const auto colon = name.find(':'); colon != std::string::npos) {
      const std::string unit = name.substr(colon + 1);
      name = name.substr(0, colon);
      if (unit == "rpm") {
        scale = 1.0 / 60.0;
      } else if (unit != "rev/s") {
        throw Error(message(path.string(),
                            ": --speed-var '",
                            scalars.speed,
                            "': the unit is rev/s or rpm, not '",
                            unit,
                            "'"));
      }
    }
    for (const std::string& a : metadata_assignments) {
      if (a.starts_with("nominal_rotation_speed_rev_s=")) {
        throw Error(message(path.string(),
                            ": the speed is given twice (--speed-var and --set "
                            "nominal_rotation_speed_rev_s)"));
      }
    }
    const double speed = scale * mat_scalar(mat, path, name, "the rotation speed");
    std::ostringstream value;
    value.precision(17);
    value << speed;
    assignments.push_back("nominal_rotation_speed_rev_s=" + value.str());
  }
  if (r.sample_rate_hz == 0.0) {
    if (!sample_rate_hz)
      throw Error(
          message(path.string(),
                  ": give the sample rate (--sample-rate-hz or --sample-rate-var NAME) or a time "
                  "variable (--time NAME)"));
    r.sample_rate_hz = *sample_rate_hz;
  }
  for (const ChannelSpec& spec : channels) {
    r.channels.push_back(channel_of(path, spec, mat_samples(mat, path, spec.column)));
    if (r.channels.back().samples.size() != r.channels.front().samples.size()) {
      throw Error(message(path.string(),
                          ": variable '",
                          spec.column,
                          "' has ",
                          r.channels.back().samples.size(),
                          " samples, '",
                          channels.front().column,
                          "' ",
                          r.channels.front().samples.size()));
    }
  }
  if (time_samples > 0 && time_samples != r.channels.front().samples.size()) {
    throw Error(message(path.string(),
                        ": time variable '",
                        time_variable,
                        "' has ",
                        time_samples,
                        " samples, the channels ",
                        r.channels.front().samples.size()));
  }
  finish_import(r, path, assignments);
  return r;
}

Recording import_daq_table(const std::filesystem::path& csv,
                           const std::vector<ChannelSpec>& channels,
                           std::optional<double> sample_rate_hz,
                           const std::vector<std::string>& metadata_assignments,
                           double time_unit_s) {
  if (channels.empty())
    throw Error(message(csv.string(), ": no channels given (--channel strain=COLUMN)"));
  check_channel_names(csv, channels);
  const auto table = reduce::read_signal_table(csv);
  Recording r;
  r.source = csv;
  for (const ChannelSpec& spec : channels) {
    const auto signal = reduce::select_signal(table, spec.column, sample_rate_hz, time_unit_s);
    if (r.sample_rate_hz == 0.0) r.sample_rate_hz = signal.sample_rate_hz;
    r.channels.push_back(channel_of(csv, spec, signal.samples));
  }
  finish_import(r, csv, metadata_assignments);
  return r;
}

}  // namespace damprig::rig
