// Our side of the LIGGGHTS comparison (bench/compare_with_liggghts.py runs both and writes the
// tables of docs/dem-validation.md). Each case prints one JSON object.
//   dem_peer_cases impact SPEED E          ball on a wall: restitution and contact time
//   dem_peer_cases pour N SEED DIR         N x 3 mm balls poured into a 20 mm cylinder; writes the
//                                          insertion (DIR/inserted.data, LIGGGHTS format) and the
//                                          settled bed (DIR/settled.data)
//   dem_peer_cases shake DIR AMPLITUDE FREQUENCY SECONDS
//                                          the settled bed of DIR shaken along z: time averages of
//                                          the granular temperature and the bed's height over the
//                                          container
// Steel: E = 200 GPa, nu = 0.3, 7850 kg/m^3; Hertz-Mindlin with history; e = 0.8, mu = 0.3 unless
// given.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "damprig/dem/diagnostics.hpp"
#include "damprig/dem/procedure.hpp"
#include "damprig/dem/simulation.hpp"

namespace {

namespace fs = std::filesystem;
using namespace damprig::dem;

constexpr double kRadius = 1.5e-3;
constexpr double kStep = 2.5e-7;
constexpr double kCavityRadius = 0.010;

// LIGGGHTS `read_data` file, atom_style granular: id type diameter density x y z.
void write_data(const fs::path& file, const std::vector<Sphere>& balls) {
  std::ofstream out(file);
  out.precision(17);
  out << "damprig dem_peer_cases\n\n" << balls.size() << " atoms\n2 atom types\n\n";
  out << "-0.012 0.012 xlo xhi\n-0.012 0.012 ylo yhi\n-0.004 0.1 zlo zhi\n\nAtoms\n\n";
  for (std::size_t i = 0; i < balls.size(); ++i) {
    const auto& x = balls[i].position_m;
    out << i + 1 << " 1 " << 2.0 * balls[i].radius_m << " 7850 " << x.x() << ' ' << x.y() << ' '
        << x.z() << '\n';
  }
}

std::vector<Sphere> read_data(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot be read");
  std::string line;
  while (std::getline(in, line) && line.rfind("Atoms", 0) != 0) {
  }
  std::vector<Sphere> balls;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    long id = 0, type = 0;
    double diameter = 0.0, density = 0.0;
    Sphere s;
    if (!(row >> id >> type >> diameter >> density >> s.position_m.x() >> s.position_m.y() >>
          s.position_m.z()))
      continue;
    s.radius_m = 0.5 * diameter;
    balls.push_back(s);
  }
  return balls;
}

// The 20 mm cylinder, floor at z = 0, open top (a far lid keeps the balls in).
SimulationSetup cylinder_setup() {
  SimulationSetup s;
  s.particle_particle = {0.8, 0.3};
  s.particle_wall = {0.8, 0.3};
  s.body_acceleration_m_s2 = {0.0, 0.0, -9.81};
  s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}};
  s.cylinders = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), kCavityRadius}};
  s.neighbour_skin_m = 0.1 * 2.0 * kRadius;
  return s;
}

int impact(double speed, double restitution) {
  SimulationSetup s;
  s.particle_particle = {restitution, 0.0};
  s.particle_wall = {restitution, 0.0};
  s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}};
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.0, 0.0, kRadius};
  ball.velocity_m_s = {0.0, 0.0, -speed};
  Simulation sim(s, {ball});
  const double dt = 1e-8;
  double contact = 0.0;
  for (long step = 0; step < 10000000; ++step) {
    sim.run(dt, 1, std::max(speed, 2.0));
    if (sim.contacts() > 0) contact += dt;
    if (sim.contacts() == 0 && sim.spheres()[0].velocity_m_s.z() > 0.0) break;
  }
  std::cout << "{\"speed_m_s\": " << speed
            << ", \"restitution\": " << sim.spheres()[0].velocity_m_s.z() / speed
            << ", \"contact_time_s\": " << contact << "}\n";
  return 0;
}

struct BedState {
  double fill_height_m = 0.0, packing_fraction = 0.0;
};

BedState measure(const std::vector<Sphere>& balls, double floor_z) {
  double sum = 0.0, solid = 0.0;
  for (const Sphere& b : balls) {
    sum += b.position_m.z() - floor_z;
    solid += 4.0 / 3.0 * std::numbers::pi * std::pow(b.radius_m, 3);
  }
  BedState out;
  out.fill_height_m = 2.0 * sum / static_cast<double>(balls.size());
  out.packing_fraction =
      solid / (std::numbers::pi * kCavityRadius * kCavityRadius * out.fill_height_m);
  return out;
}

int pour(int count, std::uint64_t seed, const fs::path& dir) {
  fs::create_directories(dir);
  DemCase c;
  c.count = count;
  c.ball_diameter_m = 2.0 * kRadius;
  c.cavity_diameter_m = 2.0 * kCavityRadius;
  c.cavity_depth_m = 0.09;
  c.cavity_axis = CavityAxis::kVibration;
  c.radius_m = 0.0;
  c.seed = seed;
  std::vector<Sphere> balls = insert_balls(c);
  for (Sphere& b : balls) b.position_m.z() += 0.5 * c.cavity_depth_m;  // floor at z = 0
  write_data(dir / "inserted.data", balls);
  Simulation sim(cylinder_setup(), balls);
  const double settle_s = 0.5;
  sim.run(kStep, static_cast<long>(settle_s / kStep), 2.0);
  write_data(dir / "settled.data", sim.spheres());
  const BedState bed = measure(sim.spheres(), 0.0);
  const EnergyState e = bed_energy(sim);
  std::cout << "{\"balls\": " << count << ", \"settle_s\": " << settle_s
            << ", \"fill_height_m\": " << bed.fill_height_m
            << ", \"packing_fraction\": " << bed.packing_fraction
            << ", \"kinetic_energy_j\": " << e.translational_j + e.rotational_j
            << ", \"contacts\": " << sim.contacts() << "}\n";
  return 0;
}

int shake(const fs::path& dir, double amplitude, double frequency, double seconds) {
  SimulationSetup s = cylinder_setup();
  s.container.motion = ContainerMotion::kPrescribed;
  s.container.amplitude_m = amplitude;
  s.container.frequency_hz = frequency;
  s.container.vibration_axis = Eigen::Vector3d::UnitZ();
  Simulation sim(s, read_data(dir / "settled.data"));
  const long per_sample = 400;  // 1e-4 s
  const long samples = static_cast<long>(seconds / (kStep * per_sample));
  double temperature = 0.0, height = 0.0;
  long averaged = 0;
  for (long k = 0; k < samples; ++k) {
    sim.run(kStep, per_sample, 2.0);
    if (k < samples / 2) continue;  // the second half, after the start-up
    double z = 0.0;
    for (const Sphere& b : sim.spheres()) z += b.position_m.z();
    height += z / static_cast<double>(sim.spheres().size()) - sim.container_displacement_m();
    temperature += granular_temperature_j(sim);
    ++averaged;
  }
  std::cout << "{\"amplitude_m\": " << amplitude << ", \"frequency_hz\": " << frequency
            << ", \"seconds\": " << seconds
            << ", \"granular_temperature_j\": " << temperature / static_cast<double>(averaged)
            << ", \"centre_height_m\": " << height / static_cast<double>(averaged) << "}\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> a(argv + 1, argv + argc);
  try {
    if (a.size() == 3 && a[0] == "impact") return impact(std::stod(a[1]), std::stod(a[2]));
    if (a.size() == 4 && a[0] == "pour") return pour(std::stoi(a[1]), std::stoull(a[2]), a[3]);
    if (a.size() == 5 && a[0] == "shake")
      return shake(a[1], std::stod(a[2]), std::stod(a[3]), std::stod(a[4]));
  } catch (const std::exception& e) {
    std::cerr << "dem_peer_cases: " << e.what() << '\n';
    return 1;
  }
  std::cerr << "usage: dem_peer_cases impact SPEED E | pour N SEED DIR | shake DIR AMPLITUDE "
               "FREQUENCY SECONDS\n";
  return 2;
}
