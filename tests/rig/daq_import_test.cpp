// DAQ exports into recordings: MATLAB files written here by matio itself (v5 and v7.3) and by HDF5
// as h5py writes them, and a CSV.
#include "damprig/rig/daq_import.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <matio.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>

#include "damprig/core/error.hpp"
#include "support/process.hpp"

namespace damprig::rig {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  return damprig::testing::scratch_path("damprig_daq_import_test", name);
}

constexpr std::size_t kSamples = 1000;
constexpr double kRate = 2048.0;

double strain_at(std::size_t k) {
  return 0.1 * std::cos(2.0 * std::numbers::pi * 8.0 * static_cast<double>(k) / kRate);
}
double tacho_at(std::size_t k) { return (k % 200) < 4 ? 5.0 : 0.0; }

// A struct `Rig` with `Out.Data` (2 x N: strain, tacho, as a DAQ app stores channels) and
// `Out.Time` (1 x N), plus a plain vector `speed` (N x 1), in the given MATLAB version.
void write_mat(const fs::path& path, mat_ft version) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
  ASSERT_NE(mat, nullptr);
  std::vector<double> data(2 * kSamples), time(kSamples), speed(kSamples, 3.5);
  for (std::size_t k = 0; k < kSamples; ++k) {
    data[2 * k] = strain_at(k);  // column-major: (1, k) then (2, k)
    data[2 * k + 1] = tacho_at(k);
    time[k] = static_cast<double>(k) / kRate;
  }
  std::size_t data_dims[2] = {2, kSamples}, time_dims[2] = {1, kSamples},
              speed_dims[2] = {kSamples, 1}, one[2] = {1, 1};
  const char* out_fields[] = {"Data", "Time"};
  const char* rig_fields[] = {"Out"};
  matvar_t* out = Mat_VarCreateStruct("Out", 2, one, out_fields, 2);
  Mat_VarSetStructFieldByName(
      out,
      "Data",
      0,
      Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, data_dims, data.data(), 0));
  Mat_VarSetStructFieldByName(
      out,
      "Time",
      0,
      Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, time_dims, time.data(), 0));
  matvar_t* rig = Mat_VarCreateStruct("Rig", 2, one, rig_fields, 1);
  Mat_VarSetStructFieldByName(rig, "Out", 0, out);
  ASSERT_EQ(Mat_VarWrite(mat, rig, MAT_COMPRESSION_NONE), 0);
  matvar_t* s = Mat_VarCreate("speed", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, speed_dims, speed.data(), 0);
  ASSERT_EQ(Mat_VarWrite(mat, s, MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(s);
  Mat_VarFree(rig);
  Mat_Close(mat);
}

std::string error_of(const fs::path& path,
                     const std::vector<ChannelSpec>& channels,
                     const std::string& time) {
  try {
    import_mat_file(path, channels, std::nullopt, time, {});
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MatImport, Version5And73FilesGiveTheirChannelsAndRateExactly) {
  for (const auto& [version, name] :
       {std::pair{MAT_FT_MAT5, "v5.mat"}, std::pair{MAT_FT_MAT73, "v73.mat"}}) {
    SCOPED_TRACE(name);
    const auto path = scratch(name);
    write_mat(path, version);
    const Recording r = import_mat_file(path,
                                        {{"strain", "Rig.Out.Data(1)", ""},
                                         {"tacho", "Rig.Out.Data(2)", ""},
                                         {"speed", "speed", ""}},
                                        std::nullopt,
                                        "Rig.Out.Time",
                                        {"radius_m=0.45", "container_id=B"});
    EXPECT_NEAR(r.sample_rate_hz, kRate, 1e-9 * kRate);
    ASSERT_EQ(r.channels.size(), 3u);
    EXPECT_EQ(r.channels[0].unit, "V");
    EXPECT_EQ(r.channels[2].unit, "rev/s");
    for (std::size_t k = 0; k < kSamples; ++k) {
      ASSERT_EQ(r.channels[0].samples[k], strain_at(k)) << k;
      ASSERT_EQ(r.channels[1].samples[k], tacho_at(k)) << k;
      ASSERT_EQ(r.channels[2].samples[k], 3.5) << k;
    }
    EXPECT_EQ(std::get<double>(r.metadata.at("radius_m")), 0.45);
    EXPECT_EQ(std::get<std::string>(r.metadata.at("container_id")), "B");
    EXPECT_EQ(std::get<std::string>(r.provenance.at("source_sha256")).size(), 64u);
  }
}

// A file of the CWRU layout: channels beside scalar variables for the sample rate (`fs`, Hz) and
// the speed (`RPM`), v5 and v7.3. The scalars give the recording's rate and nominal speed
// (1797 rpm = 29.95 rev/s); a vector named as a scalar, a scalar beside --time, a wrong unit and a
// speed given twice are refused naming the file and the variable.
TEST(MatImport, ScalarVariablesGiveTheSampleRateAndTheSpeed) {
  for (const auto& [version, name] :
       {std::pair{MAT_FT_MAT5, "scalars_v5.mat"}, std::pair{MAT_FT_MAT73, "scalars_v73.mat"}}) {
    SCOPED_TRACE(name);
    const auto path = scratch(name);
    write_mat(path, version);
    {
      mat_t* mat = Mat_Open(path.c_str(), MAT_ACC_RDWR);
      ASSERT_NE(mat, nullptr);
      std::size_t one[2] = {1, 1};
      double fs = kRate, rpm = 1797.0;
      for (auto [n, v] : {std::pair{"fs", &fs}, std::pair{"RPM", &rpm}}) {
        matvar_t* var = Mat_VarCreate(n, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, v, 0);
        ASSERT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
        Mat_VarFree(var);
      }
      Mat_Close(mat);
    }
    const std::vector<ChannelSpec> strain{{"strain", "Rig.Out.Data(1)", ""}};
    const Recording r = import_mat_file(path, strain, std::nullopt, "", {}, {"fs", "RPM:rpm"});
    EXPECT_EQ(r.sample_rate_hz, kRate);
    EXPECT_DOUBLE_EQ(std::get<double>(r.metadata.at("nominal_rotation_speed_rev_s")),
                     1797.0 / 60.0);
    const auto refused = [&](const MatScalarVariables& scalars,
                             const std::string& time,
                             const std::vector<std::string>& set) {
      try {
        import_mat_file(path, strain, std::nullopt, time, set, scalars);
      } catch (const Error& e) {
        return std::string(e.what());
      }
      return std::string("no error");
    };
    EXPECT_NE(refused({"speed", ""}, "", {})
                  .find("'speed' (the sample rate [Hz]) must be one "
                        "positive number; it holds 1000 numbers"),
              std::string::npos);
    EXPECT_NE(refused({"fs", ""}, "Rig.Out.Time", {}).find("not both"), std::string::npos);
    EXPECT_NE(refused({"fs", "RPM:rad/s"}, "", {}).find("rev/s or rpm, not 'rad/s'"),
              std::string::npos);
    EXPECT_NE(refused({"fs", "RPM"}, "", {"nominal_rotation_speed_rev_s=3"}).find("given twice"),
              std::string::npos);
    EXPECT_NE(refused({"nope", ""}, "", {}).find("no variable 'nope' (the file holds: "),
              std::string::npos);
  }
}

// A cell array c (2 x 2 of vectors, c{i,j} = 10 i + j everywhere) and a struct array s (1 x 2,
// s(k).acc = k everywhere), v5 and v7.3: each is addressed by its index, and a struct array's
// field without an index, a cell array without one and an index outside are refused.
TEST(MatImport, CellsAndStructArrayElementsAreAddressedByTheirIndices) {
  for (const auto& [version, name] :
       {std::pair{MAT_FT_MAT5, "arrays_v5.mat"}, std::pair{MAT_FT_MAT73, "arrays_v73.mat"}}) {
    SCOPED_TRACE(name);
    const auto path = scratch(name);
    {
      mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
      ASSERT_NE(mat, nullptr);
      std::size_t cell_dims[2] = {2, 2}, vector_dims[2] = {1, kSamples}, pair[2] = {1, 2};
      std::vector<std::vector<double>> values;
      matvar_t* cells = Mat_VarCreate("c", MAT_C_CELL, MAT_T_CELL, 2, cell_dims, nullptr, 0);
      for (int j = 1; j <= 2; ++j) {
        for (int i = 1; i <= 2; ++i) {
          values.emplace_back(kSamples, 10.0 * i + j);
          Mat_VarSetCell(
              cells,
              (i - 1) + 2 * (j - 1),
              Mat_VarCreate(
                  nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, vector_dims, values.back().data(), 0));
        }
      }
      ASSERT_EQ(Mat_VarWrite(mat, cells, MAT_COMPRESSION_NONE), 0);
      Mat_VarFree(cells);
      const char* fields[] = {"acc"};
      matvar_t* structs = Mat_VarCreateStruct("s", 2, pair, fields, 1);
      for (std::size_t k = 0; k < 2; ++k) {
        values.emplace_back(kSamples, static_cast<double>(k + 1));
        Mat_VarSetStructFieldByName(
            structs,
            "acc",
            k,
            Mat_VarCreate(
                nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, vector_dims, values.back().data(), 0));
      }
      ASSERT_EQ(Mat_VarWrite(mat, structs, MAT_COMPRESSION_NONE), 0);
      Mat_VarFree(structs);
      Mat_Close(mat);
    }
    const auto first_sample = [&](const std::string& variable) {
      const Recording r = import_mat_file(path, {{"strain", variable, ""}}, kRate, "", {});
      return r.channels.front().samples.front();
    };
    EXPECT_EQ(first_sample("c{1,1}"), 11.0);
    EXPECT_EQ(first_sample("c{2,1}"), 21.0);
    EXPECT_EQ(first_sample("c{1,2}"), 12.0);
    EXPECT_EQ(first_sample("c{4}"), 22.0);  // linear, column-major
    EXPECT_EQ(first_sample("s(1).acc"), 1.0);
    EXPECT_EQ(first_sample("s(2).acc"), 2.0);
    const auto refused = [&](const std::string& variable) {
      try {
        import_mat_file(path, {{"strain", variable, ""}}, kRate, "", {});
      } catch (const Error& e) {
        return std::string(e.what());
      }
      return std::string("no error");
    };
    EXPECT_NE(refused("s.acc").find("'s' is a 1 x 2 struct array: select an element as s(K).acc"),
              std::string::npos);
    EXPECT_NE(refused("c").find("select a cell as NAME{K} or NAME{I,J}"), std::string::npos);
    EXPECT_NE(refused("c{3,1}").find("the index lies outside its cell of 2 x 2"),
              std::string::npos);
    EXPECT_NE(refused("s(3).acc").find("the index lies outside its struct of 1 x 2"),
              std::string::npos);
    EXPECT_NE(refused("c{1,}").find("is not a path of names"), std::string::npos);
  }
}

// A v7.3 file as h5py writes it: an HDF5 file behind MATLAB's 512-byte user block whose
// MATLAB_class attributes are fixed-length strings padded with nulls, not terminated by one (as
// MATLAB writes them). A double vector `x` and a struct `Rig` with a double 2 x N matrix `Data`
// (HDF5's dimensions are MATLAB's reversed).
void write_h5py_style_mat(const fs::path& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t create = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_userblock(create, 512);
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, create, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t scalar = H5Screate(H5S_SCALAR);
  const auto set_class = [&](hid_t object, const char* name) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, std::strlen(name));
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    const hid_t attribute =
        H5Acreate2(object, "MATLAB_class", type, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attribute, type, name);
    H5Aclose(attribute);
    H5Tclose(type);
  };
  const auto write_dataset = [&](hid_t where,
                                 const char* name,
                                 hsize_t d0,
                                 hsize_t d1,
                                 const std::vector<double>& values) {
    const hsize_t dims[2] = {d0, d1};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t dataset =
        H5Dcreate2(where, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    set_class(dataset, "double");
    H5Dclose(dataset);
    H5Sclose(space);
  };
  std::vector<double> x(kSamples);
  for (std::size_t k = 0; k < kSamples; ++k) x[k] = strain_at(k);
  // MATLAB's 2 x N column-major is HDF5's N x 2 row-major: element (i, j) at [j][i].
  std::vector<double> by_column(2 * kSamples);
  for (std::size_t k = 0; k < kSamples; ++k) {
    by_column[2 * k] = strain_at(k);
    by_column[2 * k + 1] = tacho_at(k);
  }
  write_dataset(file, "x", 1, kSamples, x);
  const hid_t group = H5Gcreate2(file, "Rig", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  set_class(group, "struct");
  write_dataset(group, "Data", kSamples, 2, by_column);
  H5Gclose(group);
  H5Sclose(scalar);
  H5Fclose(file);
  H5Pclose(create);
  std::string header =
      "MATLAB 7.3 MAT-file, Platform: GLNXA64, Created by: a test, HDF5 schema 1.00 .";
  header.resize(128, ' ');
  header[124] = 0;
  header[125] = 2;
  header[126] = 'I';
  header[127] = 'M';
  std::fstream out(path, std::ios::in | std::ios::out | std::ios::binary);
  out.write(header.data(), 128);
}

TEST(MatImport, AV73FileWithNullPaddedClassAttributesIsReadAndListed) {
  const auto path = scratch("h5py_style.mat");
  write_h5py_style_mat(path);
  const Recording r =
      import_mat_file(path, {{"strain", "x", ""}, {"tacho", "Rig.Data(2)", ""}}, kRate, "", {});
  ASSERT_EQ(r.channels.size(), 2u);
  for (std::size_t k = 0; k < kSamples; ++k) {
    ASSERT_EQ(r.channels[0].samples[k], strain_at(k)) << k;
    ASSERT_EQ(r.channels[1].samples[k], tacho_at(k)) << k;
  }
  const std::vector<std::string> expected{
      "Rig  struct", "  Data  double 2 x 1000", "x  double 1000 x 1"};
  EXPECT_EQ(list_mat_variables(path), expected);
}

// The listing names every variable and struct field with its class and size.
TEST(MatImport, TheListingNamesVariablesAndFieldsWithClassesAndSizes) {
  const auto path = scratch("listed.mat");
  write_mat(path, MAT_FT_MAT5);
  const std::vector<std::string> lines = list_mat_variables(path);
  const std::vector<std::string> expected{"Rig  struct 1 x 1",
                                          "  Out  struct 1 x 1",
                                          "    Data  double 2 x 1000",
                                          "    Time  double 1 x 1000",
                                          "speed  double 1000 x 1"};
  EXPECT_EQ(lines, expected);
  EXPECT_THROW(list_mat_variables(scratch("absent.mat")), Error);
}

TEST(MatImport, MistakesNameTheFileAndTheVariable) {
  const auto path = scratch("mistakes.mat");
  write_mat(path, MAT_FT_MAT5);
  EXPECT_NE(error_of(path, {{"strain", "Rig.Out.Dta(1)", ""}}, "Rig.Out.Time")
                .find("mistakes.mat: variable 'Rig.Out.Dta(1)': no field 'Dta'"),
            std::string::npos);
  EXPECT_NE(error_of(path, {{"strain", "Rig.Out.Data", ""}}, "Rig.Out.Time")
                .find("is a 2 x 1000 matrix: select a row"),
            std::string::npos);
  EXPECT_NE(error_of(path, {{"strain", "Rig.Out.Data(3)", ""}}, "Rig.Out.Time")
                .find("has 2 row(s), not 3"),
            std::string::npos);
  EXPECT_NE(error_of(path, {{"strain", "nothing", ""}}, "Rig.Out.Time")
                .find("mistakes.mat: no variable 'nothing'"),
            std::string::npos);
  EXPECT_NE(error_of(path, {{"strain", "speed", ""}}, "").find("give the sample rate"),
            std::string::npos);
  // The tacho row as a time base is not uniform.
  EXPECT_NE(error_of(path, {{"strain", "speed", ""}}, "Rig.Out.Data(2)").find("uneven sampling"),
            std::string::npos);
  const auto text = scratch("text.mat");
  std::ofstream(text) << "not a mat file\n";
  EXPECT_NE(error_of(text, {{"strain", "speed", ""}}, "").find("text.mat: not a MATLAB file"),
            std::string::npos);
}

// A miss lists what the file holds; unsigned 32-bit samples are read; a channel too short to
// analyse and a time base of another length are refused.
TEST(MatImport, AMissListsWhatExistsAndLengthsAreChecked) {
  const auto path = scratch("listing.mat");
  write_mat(path, MAT_FT_MAT5);
  auto m = error_of(path, {{"strain", "X097_DE_time", ""}}, "Rig.Out.Time");
  EXPECT_NE(m.find("no variable 'X097_DE_time' (the file holds: Rig (struct 1 x 1), speed (double "
                   "1000 x 1))"),
            std::string::npos)
      << m;
  m = error_of(path, {{"strain", "Rig.Out.acc", ""}}, "Rig.Out.Time");
  EXPECT_NE(m.find("no field 'acc' (its fields: Data, Time)"), std::string::npos) << m;
  // uint32 counts, 10 samples, and a time variable of another length.
  const auto small = scratch("small.mat");
  {
    mat_t* mat = Mat_CreateVer(small.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    std::vector<std::uint32_t> counts(100);
    for (std::size_t k = 0; k < counts.size(); ++k)
      counts[k] = static_cast<std::uint32_t>(4000000000u - k);
    std::vector<double> ten(10, 1.0), t(50);
    for (std::size_t k = 0; k < t.size(); ++k) t[k] = static_cast<double>(k) * 1e-3;
    std::size_t d100[2] = {100, 1}, d10[2] = {10, 1}, d50[2] = {50, 1};
    for (matvar_t* v :
         {Mat_VarCreate("counts", MAT_C_UINT32, MAT_T_UINT32, 2, d100, counts.data(), 0),
          Mat_VarCreate("ten", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, d10, ten.data(), 0),
          Mat_VarCreate("t", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, d50, t.data(), 0)}) {
      ASSERT_EQ(Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE), 0);
      Mat_VarFree(v);
    }
    Mat_Close(mat);
  }
  const Recording r = import_mat_file(small, {{"speed", "counts", ""}}, 1000.0, "", {});
  EXPECT_EQ(r.channels[0].samples[0], 4000000000.0);
  m = error_of(small, {{"speed", "ten", ""}}, "t");
  EXPECT_NE(m.find("'ten' has 10 samples; at least 16 are needed"), std::string::npos) << m;
  m = error_of(small, {{"speed", "counts", ""}}, "t");
  EXPECT_NE(m.find("time variable 't' has 50 samples, the channels 100"), std::string::npos) << m;
}

// A file cut short is refused, naming it (matio reads the missing bytes as zeros), and so are an
// empty file and a header that claims a negative dimension.
TEST(MatImport, ATruncatedOrDamagedFileIsRefused) {
  const auto path = scratch("whole.mat");
  write_mat(path, MAT_FT_MAT5);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto cut = scratch("cut.mat");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 3 / 4);
  auto m = error_of(cut, {{"speed", "speed", ""}}, "Rig.Out.Time");
  EXPECT_NE(m.find("cut.mat: data element"), std::string::npos) << m;
  EXPECT_NE(m.find("the file is truncated"), std::string::npos) << m;
  const auto empty = scratch("empty.mat");
  std::ofstream(empty, std::ios::binary).flush();
  m = error_of(empty, {{"speed", "speed", ""}}, "");
  EXPECT_NE(m.find("empty.mat: the file is empty (0 bytes)"), std::string::npos) << m;
  // The first element's first dimension (after its 8-byte tag, the 16-byte array flags and the
  // dimensions' 8-byte tag) set to -5.
  std::string damaged = bytes;
  const std::size_t at = 128 + 8 + 16 + 8;
  const std::int32_t minus_five = -5;
  std::memcpy(damaged.data() + at, &minus_five, 4);
  const auto bad = scratch("damaged.mat");
  std::ofstream(bad, std::ios::binary) << damaged;
  m = error_of(bad, {{"speed", "speed", ""}}, "");
  EXPECT_NE(m.find("claims a dimension of -5"), std::string::npos) << m;
}

TEST(CsvImport, ChannelsFollowTheirColumnsAndUnits) {
  const auto path = scratch("export.csv");
  {
    std::ofstream out(path);
    out << "time_s,bridge_v,tacho_v\n";
    for (std::size_t k = 0; k < kSamples; ++k)
      out << static_cast<double>(k) / 1000.0 << ',' << strain_at(k) << ',' << tacho_at(k) << '\n';
  }
  const Recording r = import_daq_table(
      path, {{"strain", "bridge_v", ""}, {"tacho", "3", ""}}, std::nullopt, {"radius_m=0.3"});
  EXPECT_NEAR(r.sample_rate_hz, 1000.0, 1e-6);
  ASSERT_EQ(r.channels.size(), 2u);
  EXPECT_NEAR(
      r.channels[0].samples[10], strain_at(10), 1e-6);  // the CSV holds 6 significant digits
  EXPECT_EQ(r.channels[1].samples[2], 5.0);
  try {
    import_daq_table(path, {{"position", "2", ""}}, std::nullopt, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the unit of channel 'position' is unknown"),
              std::string::npos)
        << e.what();
  }
  // A bridge exported in mV and a speed as rpm become V and rev/s (the recording format's units).
  const Recording milli = import_daq_table(
      path, {{"strain", "bridge_v", "mV"}, {"speed", "3", "rpm"}}, std::nullopt, {});
  EXPECT_EQ(milli.channels[0].unit, "V");
  EXPECT_NEAR(milli.channels[0].samples[10], 1e-3 * strain_at(10), 1e-9);
  EXPECT_EQ(milli.channels[1].unit, "rev/s");
  EXPECT_NEAR(milli.channels[1].samples[2], 5.0 / 60.0, 1e-15);
}

// What a recording cannot hold is refused at the import, naming the export: a channel given twice,
// a unit a known channel cannot be converted from, metadata given twice, a key with a unit that
// is not a finite number, a negative radius.
TEST(CsvImport, MistakesAreRefusedAtTheImport) {
  const auto path = scratch("export_mistakes.csv");
  {
    std::ofstream out(path);
    out << "time_s,bridge_v,tacho_v\n";
    for (std::size_t k = 0; k < kSamples; ++k)
      out << static_cast<double>(k) / 1000.0 << ',' << strain_at(k) << ',' << tacho_at(k) << '\n';
  }
  const auto refused = [&](const std::vector<ChannelSpec>& channels,
                           const std::vector<std::string>& metadata,
                           const std::string& why) {
    try {
      import_daq_table(path, channels, std::nullopt, metadata);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("export_mistakes.csv: " + why), std::string::npos)
          << e.what();
    }
  };
  refused({{"strain", "2", ""}, {"strain", "3", ""}}, {}, "channel 'strain' is given twice");
  refused({{"strain", "2", "m/s"}},
          {},
          "channel 'strain' is a bridge_voltage in V; its unit 'm/s' cannot be converted");
  refused({{"strain", "2", ""}},
          {"radius_m=0.4", "radius_m=0.5"},
          "metadata 'radius_m' is given twice");
  refused(
      {{"strain", "2", ""}}, {"radius_m=abc"}, "metadata radius_m = 'abc' must be a finite number");
  refused({{"strain", "2", ""}},
          {"fill_mass_kg=nan"},
          "metadata fill_mass_kg = 'nan' must be a finite number");
  refused(
      {{"strain", "2", ""}}, {"radius_m=-0.45"}, "metadata radius_m = -0.45 must not be negative");
  EXPECT_NO_THROW(import_daq_table(path,
                                   {{"strain", "2", ""}},
                                   std::nullopt,
                                   {"radius_m=0.45", "container_id=B", "operator_notes=x"}));
}

}  // namespace
}  // namespace damprig::rig
