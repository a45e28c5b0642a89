#include "damprig/dem/bed_state.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "damprig/core/error.hpp"
#include "hdf5_file.hpp"

namespace damprig::dem {
namespace {

using damprig::detail::message;
constexpr int kFormatVersion = 1;

std::vector<double> flatten(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& x : v) out.insert(out.end(), x.data(), x.data() + 3);
  return out;
}

// Reads an [n x columns] dataset (a vector when columns is 0) and checks its shape and values.
std::vector<double> read_table(const hdf5::File& file,
                               hid_t group,
                               const std::string& where,
                               const std::string& name,
                               std::size_t rows,
                               std::size_t columns) {
  std::vector<std::size_t> shape;
  std::vector<double> v = hdf5::read_array(file, group, name, shape);
  const std::vector<std::size_t> wanted =
      columns == 0 ? std::vector<std::size_t>{rows} : std::vector<std::size_t>{rows, columns};
  // An empty table may be stored as a zero-length vector.
  const bool empty_ok = rows == 0 && v.empty();
  if (shape != wanted && !empty_ok) {
    throw Error(message(file.name(),
                        ": ",
                        where,
                        "/",
                        name,
                        " has ",
                        v.size(),
                        " values, expected ",
                        rows,
                        columns > 0 ? message(" x ", columns) : std::string()));
  }
  for (const double x : v) {
    if (!std::isfinite(x))
      throw Error(message(file.name(), ": ", where, "/", name, " holds a non-finite value"));
  }
  return v;
}

Eigen::Vector3d row3(const std::vector<double>& v, std::size_t k) {
  return {v[3 * k], v[3 * k + 1], v[3 * k + 2]};
}

template <typename Entry>
void write_histories(const hdf5::File& file,
                     hid_t group,
                     const std::vector<Entry>& entries,
                     const char* key_name,
                     const auto& key) {
  std::vector<double> keys, spring, torque, stiffness, overlap;
  for (const Entry& e : entries) {
    const auto [a, b] = key(e);
    keys.push_back(a);
    keys.push_back(b);
    spring.insert(spring.end(),
                  e.history.tangential_spring_m.data(),
                  e.history.tangential_spring_m.data() + 3);
    torque.insert(
        torque.end(), e.history.rolling_torque_nm.data(), e.history.rolling_torque_nm.data() + 3);
    stiffness.push_back(e.history.tangential_stiffness_n_m);
    stiffness.push_back(e.history.rolling_stiffness_nm_rad);
    overlap.push_back(e.history.overlap_m);
  }
  const std::size_t n = entries.size();
  hdf5::write_array(file, group, key_name, {n, 2}, keys);
  hdf5::write_array(file, group, "tangential_spring_m", {n, 3}, spring);
  hdf5::write_array(file, group, "rolling_torque_nm", {n, 3}, torque);
  hdf5::write_array(file, group, "stiffness", {n, 2}, stiffness);
  hdf5::write_array(file, group, "overlap_m", {n}, overlap);
}

// Reads the histories of /pairs or /walls; `make(a, b, history)` checks the keys and builds an
// entry.
template <typename Entry>
std::vector<Entry> read_histories(const hdf5::File& file,
                                  const std::string& where,
                                  const char* key_name,
                                  const auto& make) {
  const auto group = hdf5::open_group(file, file.root(), where);
  std::vector<std::size_t> shape;
  const std::vector<double> keys = hdf5::read_array(file, group.get(), key_name, shape);
  const std::size_t n = keys.size() / 2;
  if (keys.size() % 2 != 0)
    throw Error(message(file.name(), ": ", where, "/", key_name, " must have two columns"));
  const auto keys_checked = read_table(file, group.get(), where, key_name, n, 2);
  const auto spring = read_table(file, group.get(), where, "tangential_spring_m", n, 3);
  const auto torque = read_table(file, group.get(), where, "rolling_torque_nm", n, 3);
  const auto stiffness = read_table(file, group.get(), where, "stiffness", n, 2);
  const auto overlap = read_table(file, group.get(), where, "overlap_m", n, 0);
  std::vector<Entry> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    ContactHistory h;
    h.tangential_spring_m = row3(spring, k);
    h.rolling_torque_nm = row3(torque, k);
    h.tangential_stiffness_n_m = stiffness[2 * k];
    h.rolling_stiffness_nm_rad = stiffness[2 * k + 1];
    h.overlap_m = overlap[k];
    out.push_back(make(keys_checked[2 * k], keys_checked[2 * k + 1], h));
  }
  return out;
}

}  // namespace

const char* bed_stage_name(BedStage stage) {
  switch (stage) {
    case BedStage::kSettled:
      return "settled";
    case BedStage::kAtRelease:
      return "at_release";
    default:
      return "inserted";
  }
}

BedState bed_of(std::vector<Sphere> balls) {
  BedState s;
  const std::size_t n = balls.size();
  s.force_n.assign(n, Eigen::Vector3d::Zero());
  s.torque_nm.assign(n, Eigen::Vector3d::Zero());
  s.wall_force_n.assign(n, Eigen::Vector3d::Zero());
  s.dissipated_j.assign(n, DissipationRecord{});
  for (const Sphere& b : balls) s.reference_position_m.push_back(b.position_m);
  s.balls = std::move(balls);
  return s;
}

void save_bed_state(const std::filesystem::path& path,
                    const BedState& s,
                    const std::map<std::string, BedAttribute>& attributes) {
  hdf5::write_file_atomically(path, [&](hdf5::File& file) {
    for (const auto& [key, value] : attributes)
      hdf5::write_attribute(file, file.root(), key, value);
    hdf5::write_attribute(file, file.root(), "format", std::string("damprig-bed"));
    hdf5::write_attribute(file, file.root(), "format_version", static_cast<double>(kFormatVersion));
    hdf5::write_attribute(file, file.root(), "stage", std::string(bed_stage_name(s.stage)));
    hdf5::write_attribute(file, file.root(), "time_s", s.time_s);
    hdf5::write_attribute(
        file, file.root(), "container_displacement_m", s.container_displacement_m);
    hdf5::write_attribute(file, file.root(), "container_velocity_m_s", s.container_velocity_m_s);
    hdf5::write_attribute(
        file, file.root(), "container_damper_dissipated_j", s.container_damper_dissipated_j);
    hdf5::write_attribute(file, file.root(), "container_work_j", s.container_work_j);
    hdf5::write_attribute(
        file,
        file.root(),
        "units",
        std::string("SI: m, m/s, rad/s, N, N m, J; time_s since the insertion of the balls"));
    const std::size_t n = s.balls.size();
    const auto balls = hdf5::create_group(file, file.root(), "balls");
    std::vector<double> radius;
    std::vector<Eigen::Vector3d> x, v, w;
    for (const Sphere& b : s.balls) {
      radius.push_back(b.radius_m);
      x.push_back(b.position_m);
      v.push_back(b.velocity_m_s);
      w.push_back(b.angular_velocity_rad_s);
    }
    hdf5::write_array(file, balls.get(), "radius_m", {n}, radius);
    hdf5::write_array(file, balls.get(), "position_m", {n, 3}, flatten(x));
    hdf5::write_array(file, balls.get(), "velocity_m_s", {n, 3}, flatten(v));
    hdf5::write_array(file, balls.get(), "angular_velocity_rad_s", {n, 3}, flatten(w));
    hdf5::write_array(file, balls.get(), "force_n", {n, 3}, flatten(s.force_n));
    hdf5::write_array(file, balls.get(), "torque_nm", {n, 3}, flatten(s.torque_nm));
    hdf5::write_array(file, balls.get(), "wall_force_n", {n, 3}, flatten(s.wall_force_n));
    hdf5::write_array(
        file, balls.get(), "reference_position_m", {n, 3}, flatten(s.reference_position_m));
    std::vector<double> d;
    for (const DissipationRecord& r : s.dissipated_j) d.insert(d.end(), r.begin(), r.end());
    hdf5::write_array(file, balls.get(), "dissipated_j", {n, 8}, d);
    const auto pairs = hdf5::create_group(file, file.root(), "pairs");
    write_histories(file, pairs.get(), s.pairs, "ball", [](const PairHistory& p) {
      return std::pair<double, double>(p.first, p.second);
    });
    const auto walls = hdf5::create_group(file, file.root(), "walls");
    write_histories(file, walls.get(), s.walls, "ball_wall", [](const WallHistory& p) {
      return std::pair<double, double>(p.ball, p.wall);
    });
  });
}

BedState load_bed_state(const std::filesystem::path& path,
                        std::map<std::string, BedAttribute>* attributes) {
  if (!std::filesystem::exists(path)) throw Error(message(path.string(), ": no such file"));
  const auto file = hdf5::File::open_read_only(path);
  const auto root = hdf5::read_attributes(file, file.root(), "the root group");
  if (hdf5::attribute_text(root, "format") != "damprig-bed") {
    throw Error(message(
        path.string(),
        ": not a damprig bed file (format attribute '",
        hdf5::attribute_text(root, "format"),
        "', expected 'damprig-bed' from damprig dem run --save-settled or --save-release)"));
  }
  if (hdf5::attribute_number(root, "format_version") != kFormatVersion) {
    throw Error(message(path.string(),
                        ": bed file format_version ",
                        hdf5::attribute_number(root, "format_version"),
                        ", this damprig reads version ",
                        kFormatVersion));
  }
  BedState s;
  const std::string stage = hdf5::attribute_text(root, "stage");
  if (stage == "settled") {
    s.stage = BedStage::kSettled;
  } else if (stage == "at_release") {
    s.stage = BedStage::kAtRelease;
  } else if (stage == "inserted") {
    s.stage = BedStage::kInserted;
  } else {
    throw Error(message(
        path.string(), ": unknown bed stage '", stage, "' (inserted, settled or at_release)"));
  }
  const auto number = [&](const char* key) {
    const double v = hdf5::attribute_number(root, key);
    if (!std::isfinite(v))
      throw Error(message(path.string(), ": root attribute ", key, " is missing or not finite"));
    return v;
  };
  s.time_s = number("time_s");
  s.container_displacement_m = number("container_displacement_m");
  s.container_velocity_m_s = number("container_velocity_m_s");
  s.container_damper_dissipated_j = number("container_damper_dissipated_j");
  s.container_work_j = number("container_work_j");
  const auto balls = hdf5::open_group(file, file.root(), "balls");
  const std::vector<double> radius = hdf5::read_vector(file, balls.get(), "radius_m");
  const std::size_t n = radius.size();
  if (n == 0) throw Error(message(path.string(), ": the bed holds no balls"));
  const auto table = [&](const char* name, std::size_t columns) {
    return read_table(file, balls.get(), "balls", name, n, columns);
  };
  const auto x = table("position_m", 3), v = table("velocity_m_s", 3),
             w = table("angular_velocity_rad_s", 3);
  const auto f = table("force_n", 3), t = table("torque_nm", 3), fw = table("wall_force_n", 3);
  const auto x0 = table("reference_position_m", 3), d = table("dissipated_j", 8);
  for (std::size_t k = 0; k < n; ++k) {
    if (!(radius[k] > 0.0) || !std::isfinite(radius[k])) {
      throw Error(
          message(path.string(), ": balls/radius_m[", k, "] = ", radius[k], " m must be positive"));
    }
    s.balls.push_back({radius[k], row3(x, k), row3(v, k), row3(w, k)});
    s.force_n.push_back(row3(f, k));
    s.torque_nm.push_back(row3(t, k));
    s.wall_force_n.push_back(row3(fw, k));
    s.reference_position_m.push_back(row3(x0, k));
    DissipationRecord r;
    for (std::size_t c = 0; c < r.size(); ++c) r[c] = d[8 * k + c];
    s.dissipated_j.push_back(r);
  }
  const auto id = [&](double value, const char* what) {
    if (value != std::floor(value) || value < 0.0 || value >= static_cast<double>(n)) {
      throw Error(message(
          path.string(), ": ", what, " ", value, " is not a ball of the bed (0 to ", n - 1, ")"));
    }
    return static_cast<int>(value);
  };
  s.pairs = read_histories<PairHistory>(
      file, "pairs", "ball", [&](double a, double b, const ContactHistory& h) {
        const int i = id(a, "pair ball"), j = id(b, "pair ball");
        if (i >= j)
          throw Error(message(
              path.string(), ": pairs/ball row (", i, ", ", j, ") must have first < second"));
        return PairHistory{i, j, h};
      });
  s.walls = read_histories<WallHistory>(
      file, "walls", "ball_wall", [&](double a, double b, const ContactHistory& h) {
        if (b != std::floor(b) || b < 0.0 || b > 1000.0)
          throw Error(message(path.string(), ": wall index ", b, " is out of range"));
        return WallHistory{id(a, "wall contact ball"), static_cast<int>(b), h};
      });
  // A history's stiffnesses and overlap are magnitudes, and each contact has one history: a second
  // row for the same pair or ball and wall would silently replace the first.
  const auto check_history = [&](const ContactHistory& h, const char* group, std::size_t row) {
    if (h.tangential_stiffness_n_m < 0.0 || h.rolling_stiffness_nm_rad < 0.0 || h.overlap_m < 0.0) {
      throw Error(message(path.string(),
                          ": ",
                          group,
                          " row ",
                          row,
                          ": stiffness (",
                          h.tangential_stiffness_n_m,
                          " N/m, ",
                          h.rolling_stiffness_nm_rad,
                          " N m/rad) and overlap_m (",
                          h.overlap_m,
                          " m) must not be negative"));
    }
  };
  const auto check_unique = [&](std::vector<std::pair<int, int>> keys, const char* group) {
    std::sort(keys.begin(), keys.end());
    const auto twice = std::adjacent_find(keys.begin(), keys.end());
    if (twice != keys.end()) {
      throw Error(message(path.string(),
                          ": ",
                          group,
                          " holds (",
                          twice->first,
                          ", ",
                          twice->second,
                          ") twice: one history a contact"));
    }
  };
  std::vector<std::pair<int, int>> keys;
  for (std::size_t r = 0; r < s.pairs.size(); ++r) {
    check_history(s.pairs[r].history, "pairs", r);
    keys.emplace_back(s.pairs[r].first, s.pairs[r].second);
  }
  check_unique(keys, "pairs/ball");
  keys.clear();
  for (std::size_t r = 0; r < s.walls.size(); ++r) {
    check_history(s.walls[r].history, "walls", r);
    keys.emplace_back(s.walls[r].ball, s.walls[r].wall);
  }
  check_unique(keys, "walls/ball_wall");
  if (attributes != nullptr) {
    attributes->clear();
    for (const auto& [key, value] : root) attributes->emplace(key, value);
  }
  return s;
}

}  // namespace damprig::dem
