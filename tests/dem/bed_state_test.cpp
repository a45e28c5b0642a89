// The bed's state as a value: restore-and-continue against an uninterrupted run (bit for bit), the
// bed file's round trip and its refusals, contact parameters changed between two runs, and the
// energy balance of a driven container (its work on the balls).
#include "damprig/dem/bed_state.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "damprig/core/error.hpp"
#include "damprig/dem/diagnostics.hpp"
#include "damprig/dem/simulation.hpp"

namespace damprig::dem {
namespace {

namespace fs = std::filesystem;
constexpr double kRadius = 1.5e-3;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "damprig_bed_state_test";
  fs::create_directories(dir);
  return dir / name;
}

// 40 frictional, rolling balls dropped into a cylinder on an SDOF mount that starts displaced:
// every part of the state (springs, rolling torques, wall contacts, the container) is exercised.
SimulationSetup bed_setup(ContainerMotion motion = ContainerMotion::kSdof) {
  SimulationSetup s;
  s.model = NormalModel::kHertzMindlin;
  s.particle_particle = {0.3, 0.3, 0.02};  // a dead bed: it lands and stays in contact
  s.particle_wall = {0.3, 0.4, 0.01};
  s.rolling = RollingModel::kElasticPlastic;
  s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()},
              {Eigen::Vector3d(0, 0, 0.03), -Eigen::Vector3d::UnitZ()}};
  s.cylinders = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.008}};
  s.body_acceleration_m_s2 = {0.0, 0.0, -9.81};
  s.container.motion = motion;
  s.container.vibration_axis = Eigen::Vector3d::UnitZ();
  s.container.mass_kg = 0.05;
  s.container.stiffness_n_m = 0.05 * std::pow(2.0 * std::numbers::pi * 30.0, 2);
  s.container.damping_n_s_m = 0.1;
  s.container.initial_displacement_m = 2e-4;  // 0.7 g at 30 Hz: the bed stays seated
  s.container.amplitude_m = 1e-4;
  s.container.frequency_hz = 40.0;
  return s;
}

std::vector<Sphere> dropped_balls(int count = 40) {
  std::vector<Sphere> balls;
  for (int k = 0; k < count; ++k) {
    Sphere b;
    b.radius_m = kRadius;
    b.position_m = {-0.004 + 0.004 * (k % 3) + 0.0001 * (k % 7),
                    -0.004 + 0.004 * ((k / 3) % 3),
                    0.002 + 0.0035 * (k / 9)};
    b.velocity_m_s = {0.05 * ((k * 7) % 5 - 2), 0.05 * ((k * 3) % 5 - 2), -0.2};
    balls.push_back(b);
  }
  return balls;
}

void expect_same_bits(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.spheres().size(), b.spheres().size());
  for (std::size_t i = 0; i < a.spheres().size(); ++i) {
    ASSERT_EQ(a.spheres()[i].position_m, b.spheres()[i].position_m) << "ball " << i;
    ASSERT_EQ(a.spheres()[i].velocity_m_s, b.spheres()[i].velocity_m_s) << "ball " << i;
    ASSERT_EQ(a.spheres()[i].angular_velocity_rad_s, b.spheres()[i].angular_velocity_rad_s)
        << "ball " << i;
  }
  ASSERT_EQ(a.container_displacement_m(), b.container_displacement_m());
  ASSERT_EQ(a.container_velocity_m_s(), b.container_velocity_m_s());
  ASSERT_EQ(a.time_s(), b.time_s());
  const EnergyState x = bed_energy(a), y = bed_energy(b);
  EXPECT_EQ(x.total(), y.total());
  EXPECT_EQ(x.dissipated(), y.dissipated());
  EXPECT_EQ(x.ball_ball.friction_j, y.ball_ball.friction_j);
  EXPECT_EQ(x.ball_wall.rolling_j, y.ball_wall.rolling_j);
  EXPECT_EQ(x.tangential_elastic_j, y.tangential_elastic_j);
  EXPECT_EQ(x.container_work_j, y.container_work_j);
}

TEST(BedState, RestoreAndContinueGivesTheBitsOfAnUninterruptedRun) {
  for (ContainerMotion motion : {ContainerMotion::kSdof, ContainerMotion::kPrescribed}) {
    const SimulationSetup setup = bed_setup(motion);
    Simulation whole(setup, dropped_balls());
    const double dt = whole.stable_time_step_s(2.0);
    whole.run(dt, 180000, 2.0);  // 59 ms: the balls have landed and touch each other and the walls
    const BedState middle = whole.state();
    // The state holds contacts of every kind at the cut, or the test would prove little.
    ASSERT_GT(middle.pairs.size(), 10u);
    ASSERT_GT(middle.walls.size(), 10u);
    whole.run(dt, 30000, 2.0);  // the uninterrupted run goes on
    Simulation restored = Simulation::restore(setup, middle);
    restored.run(dt, 30000, 2.0);
    expect_same_bits(whole, restored);

    // The same through a bed file.
    const fs::path file = scratch("middle.h5");
    save_bed_state(file, middle, {{"note", std::string("test")}});
    Simulation from_file = Simulation::restore(setup, load_bed_state(file));
    from_file.run(dt, 30000, 2.0);
    expect_same_bits(whole, from_file);
  }
}

TEST(BedState, FileRoundTripKeepsEveryValue) {
  Simulation sim(bed_setup(), dropped_balls());
  sim.run(sim.stable_time_step_s(2.0), 12000, 2.0);
  BedState s = sim.state();
  s.stage = BedStage::kSettled;
  const fs::path file = scratch("round_trip.h5");
  save_bed_state(file, s, {{"case_sha256", std::string("abc")}, {"count", 40.0}});
  std::map<std::string, BedAttribute> attributes;
  const BedState back = load_bed_state(file, &attributes);
  EXPECT_EQ(back.stage, BedStage::kSettled);
  EXPECT_EQ(back.time_s, s.time_s);
  EXPECT_EQ(std::get<std::string>(attributes.at("case_sha256")), "abc");
  ASSERT_EQ(back.balls.size(), s.balls.size());
  for (std::size_t i = 0; i < s.balls.size(); ++i) {
    EXPECT_EQ(back.balls[i].position_m, s.balls[i].position_m);
    EXPECT_EQ(back.force_n[i], s.force_n[i]);
    EXPECT_EQ(back.dissipated_j[i], s.dissipated_j[i]);
  }
  ASSERT_EQ(back.pairs.size(), s.pairs.size());
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    EXPECT_EQ(back.pairs[k].first, s.pairs[k].first);
    EXPECT_EQ(back.pairs[k].second, s.pairs[k].second);
    EXPECT_EQ(back.pairs[k].history.tangential_spring_m, s.pairs[k].history.tangential_spring_m);
    EXPECT_EQ(back.pairs[k].history.rolling_torque_nm, s.pairs[k].history.rolling_torque_nm);
  }
  ASSERT_EQ(back.walls.size(), s.walls.size());
  EXPECT_EQ(back.container_displacement_m, s.container_displacement_m);
}

// Loading `file` must fail with a message that names it and says `why`.
void refused(const fs::path& file, const std::string& why) {
  try {
    load_bed_state(file);
    ADD_FAILURE() << file << " was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

TEST(BedState, BadFilesAreRefusedWithTheirName) {
  refused(scratch("missing.h5"), "no such file");
  const fs::path text = scratch("text.h5");
  std::ofstream(text) << "not hdf5\n";
  refused(text, "text.h5");
  // An HDF5 file that is not a bed (no format attribute).
  const fs::path other = scratch("other.h5");
  const hid_t id = H5Fcreate(other.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(id, 0);
  H5Fclose(id);
  refused(other, "not a damprig bed file");
}

// Rows that a file can hold but a bed cannot: a contact with two histories (the second would
// silently replace the first) and a negative stiffness (a spring storing negative energy).
TEST(BedState, DuplicateContactsAndNegativeStiffnessesAreRefused) {
  Simulation sim(bed_setup(), dropped_balls());
  for (int k = 0; k < 40 && sim.state().pairs.empty(); ++k)
    sim.run(sim.stable_time_step_s(2.0), 2000, 2.0);
  const BedState good = sim.state();
  ASSERT_FALSE(good.pairs.empty());
  ASSERT_FALSE(good.walls.empty());
  const auto saved = [](const BedState& bed, const std::string& name) {
    save_bed_state(scratch(name), bed, {});
    return scratch(name);
  };
  BedState pair_twice = good;
  pair_twice.pairs.push_back(good.pairs.front());
  refused(saved(pair_twice, "pair_twice.h5"), "twice");
  BedState wall_twice = good;
  wall_twice.walls.push_back(good.walls.back());
  refused(saved(wall_twice, "wall_twice.h5"), "twice");
  BedState negative = good;
  negative.pairs.back().history.tangential_stiffness_n_m = -1.0;
  refused(saved(negative, "negative_stiffness.h5"), "must not be negative");
  BedState rolling = good;
  rolling.walls.front().history.rolling_stiffness_nm_rad = -1e-3;
  refused(saved(rolling, "negative_rolling.h5"), "must not be negative");
  // The bed itself loads.
  save_bed_state(scratch("good.h5"), good, {});
  EXPECT_EQ(load_bed_state(scratch("good.h5")).pairs.size(), good.pairs.size());
}

TEST(BedState, AContactHistoryBetweenBallsApartIsRefused) {
  BedState s = bed_of(dropped_balls(2));  // balls 4 mm apart, 3 mm diameter
  s.pairs.push_back({0, 1, ContactHistory{}});
  s.pairs.back().history.overlap_m = 1e-6;
  EXPECT_THROW(Simulation::restore(bed_setup(), s), Error);
  BedState w = bed_of(dropped_balls(2));
  w.walls.push_back({0, 7, ContactHistory{}});  // the setup has three walls
  EXPECT_THROW(Simulation::restore(bed_setup(), w), Error);
}

// A ball dropped on a plane: the rebound's restitution is the law's, so changing the law between
// two impacts must change the second rebound to the new value (the linear law gives e exactly).
TEST(BedState, ContactParametersChangeBetweenTwoRuns) {
  SimulationSetup s;
  s.model = NormalModel::kLinearSpringDashpot;
  s.particle_wall = {0.9, 0.0};
  s.planes = {{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()}};
  Sphere ball;
  ball.radius_m = kRadius;
  ball.position_m = {0.0, 0.0, kRadius + 1e-5};
  ball.velocity_m_s = {0.0, 0.0, -0.5};
  Simulation sim(s, {ball});
  const double dt = sim.stable_time_step_s(0.5) / 10.0;
  const auto bounce = [&] {  // runs until the ball leaves the wall upwards, returns v_out / v_in
    const double in = -sim.spheres()[0].velocity_m_s.z();
    bool touched = false;
    for (long k = 0; k < 200000; ++k) {
      sim.run(dt, 1, 0.5);
      touched = touched || sim.contacts() > 0;
      if (touched && sim.contacts() == 0) break;
    }
    return sim.spheres()[0].velocity_m_s.z() / in;
  };
  EXPECT_NEAR(bounce(), 0.9, 0.002);
  // Send it back down and change the law while it flies.
  BedState state = sim.state();
  state.balls[0].velocity_m_s.z() = -0.5;
  Simulation again = Simulation::restore(s, state);
  ContactParameters p = s.contact_parameters();
  p.particle_wall.restitution = 0.5;
  again.set_contact_parameters(p);
  const double in = 0.5;
  bool touched = false;
  for (long k = 0; k < 400000; ++k) {
    again.run(dt, 1, 0.5);
    touched = touched || again.contacts() > 0;
    if (touched && again.contacts() == 0) break;
  }
  EXPECT_NEAR(again.spheres()[0].velocity_m_s.z() / in, 0.5, 0.002);
}

// A bed shaken by a prescribed container: the balls' energy plus what was dissipated equals the
// work the walls did on them (energy conservation), which the bookkeeping only closes with the
// container's work counted.
TEST(BedState, DrivenContainerWorkClosesTheEnergyBalance) {
  SimulationSetup s = bed_setup(ContainerMotion::kPrescribed);
  s.container.amplitude_m = 1.5e-3;
  s.container.frequency_hz = 50.0;  // peak acceleration 15 g: the bed is fluidised
  Simulation sim(s, dropped_balls());
  // The bookkeeping of a velocity-Verlet step is first order in dt (the dashpots see half-step
  // velocities): on this bed 1.6 % of the turnover at the stable step, 0.38 % at a quarter of it.
  const double dt = sim.stable_time_step_s(2.0) / 4.0;
  const EnergyState start = bed_energy(sim);
  sim.run(dt, static_cast<long>(0.03 / dt), 2.0);  // 1.5 cycles
  const EnergyState end = bed_energy(sim);
  const double work = end.container_work_j - start.container_work_j;
  const double dissipated = end.dissipated() - start.dissipated();
  ASSERT_GT(std::abs(work), 1e-4);  // the walls did shake the bed
  ASSERT_GT(dissipated, 1e-4);
  const double turnover = dissipated + std::abs(work);
  const double imbalance = (end.total() - start.total()) + dissipated - work;
  EXPECT_LT(std::abs(imbalance), 0.01 * turnover)
      << "work " << work << " J, dissipated " << dissipated;
  // Without the container's work the books would be off by the work itself.
  EXPECT_GT(std::abs(imbalance - work), 0.3 * turnover);
}

}  // namespace
}  // namespace damprig::dem
