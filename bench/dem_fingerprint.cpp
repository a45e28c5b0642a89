// The numbers of a short DEM run as a SHA-256 hash, to compare two builds of damprig (CI compares
// the default build with a DAMPRIG_NATIVE_ARCH one and a DAMPRIG_SIMD_DISPATCH=OFF one):
// data/dem/B_3mm.toml shortened to 0.02 s of settling, a 0.01 s ramp, a 0.005 s hold and 0.02 s of
// decay, once as shipped (the contact blocks) and once with rolling resistance (the one-contact
// update). Same hash, same bits.
//
// usage: dem_fingerprint CASE.toml
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "damprig/core/output_file.hpp"
#include "damprig/dem/procedure.hpp"

namespace {

using namespace damprig::dem;

// The bytes of every double, in order (hashed with the provenance's SHA-256).
struct RunBytes {
  std::string bytes;
  void add(double x) { bytes.append(reinterpret_cast<const char*>(&x), sizeof x); }
  void add(const std::vector<double>& v) {
    for (double x : v) add(x);
  }
  void add(const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) add(v[k]);
  }
};

std::string fingerprint(DemCase c) {
  c.settle_max_s = 0.02;
  c.ramp_s = 0.01;
  c.hold_min_s = c.hold_max_s = 0.005;
  c.decay_s = 0.02;
  const DemRunResult r = run_dem_case(beam_at_speed(c));
  RunBytes f;
  f.add(r.tip_displacement_m);
  f.add(r.kinetic_energy_j);
  f.add(r.dissipated_energy_j);
  f.add(r.granular_temperature_j);
  for (const Sphere& s : r.final_balls) {
    f.add(s.position_m);
    f.add(s.velocity_m_s);
    f.add(s.angular_velocity_rad_s);
  }
  f.add(r.energy_balance_error);
  return damprig::sha256_text(f.bytes);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: dem_fingerprint CASE.toml\n");
    return 2;
  }
  try {
    DemCase c = read_dem_case(argv[1]);
    std::printf("%s as given: %s\n", argv[1], fingerprint(c).c_str());
    c.rolling = RollingModel::kElasticPlastic;
    c.ball_ball.rolling_friction = c.ball_wall.rolling_friction = 0.05;
    std::printf("%s with rolling resistance: %s\n", argv[1], fingerprint(c).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dem_fingerprint: %s\n", e.what());
    return 1;
  }
  return 0;
}
