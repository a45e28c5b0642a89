// The rig's procedure in phases: a validation case without settling or hold, the stop rules of the
// decay against the damped oscillator's closed form, one time origin, the energy balance of fixed
// and prescribed containers, and a bed settled once, saved and released equal to a run in one go.
#include "damprig/dem/procedure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "damprig/core/error.hpp"

namespace damprig::dem {
namespace {

constexpr double kPi = std::numbers::pi;

// One 3 mm ball in a radial cavity (axis x), gravity along -z: it lies on the side wall.
DemCase one_ball_on_beam() {
  DemCase c;
  c.count = 1;
  c.ball_diameter_m = 0.003;
  c.cavity_diameter_m = 0.012;
  c.cavity_depth_m = 0.012;
  c.radius_m = 0.0;  // no rotation: the radius does not matter
  c.rotation_speed_rev_s = 0.0;
  c.motion = ContainerMotion::kSdof;
  c.equivalent_mass_kg = 0.0943;
  c.natural_frequency_hz = 10.0;
  c.damping_ratio = 0.02;
  c.release_displacement_m = 0.001;  // peak acceleration 0.4 g: the ball stays on the wall
  c.settle_max_s = 0.05;
  c.ramp_s = 0.02;
  c.hold_min_s = 0.02;
  c.hold_max_s = 0.02;
  c.decay_s = 3.0;
  c.output_interval_s = 5e-4;
  return c;
}

// A ball in free fall from rest in a fixed container: no settling, no ramp, no hold, so the record
// starts at the release with the ball where it was placed.
DemCase free_fall() {
  DemCase c;
  c.count = 1;
  c.ball_diameter_m = 0.003;
  c.cavity_diameter_m = 0.02;
  c.cavity_depth_m = 0.02;
  c.cavity_axis = CavityAxis::kVibration;  // axis z: the ball falls along it
  c.radius_m = 0.0;
  c.motion = ContainerMotion::kFixed;
  Sphere ball;
  ball.radius_m = 0.0015;
  ball.position_m = {0.0, 0.0, 0.008};  // 8 mm above the centre, 16.5 mm above the lower cap
  c.explicit_balls = {ball};
  c.settle_max_s = 0.0;
  c.ramp_s = 0.0;
  c.hold_min_s = 0.0;
  c.hold_max_s = 0.0;
  c.decay_s = 0.02;  // falls 2 mm
  c.output_interval_s = 1e-3;
  return c;
}

TEST(Procedure, ValidationCaseRunsWithoutSettlingOrHold) {
  // Velocity Verlet is exact for a constant force: z(t) = z0 - g t^2 / 2.
  const DemCase c = free_fall();
  const DemRunResult r = run_dem_case(c);
  EXPECT_EQ(r.release_index, 0u);
  EXPECT_EQ(r.release_time_s, 0.0);
  EXPECT_EQ(r.record_start_time_s, 0.0);
  ASSERT_EQ(r.snapshots.size(), 2u);
  EXPECT_EQ(r.snapshots.front().time_s, 0.0);
  EXPECT_EQ(r.snapshots.front().balls[0].position_m.z(), 0.008);
  const double t = static_cast<double>(r.steps) * r.time_step_s;
  EXPECT_NEAR(t, 0.02, 1e-3);
  EXPECT_NEAR(r.final_balls[0].position_m.z(), 0.008 - 0.5 * 9.81 * t * t, 1e-12);
}

TEST(Procedure, DecayStopsAfterTheCyclesAsked) {
  DemCase c = one_ball_on_beam();
  c.decay_cycles = 5;
  const DemRunResult r = run_dem_case(c);
  EXPECT_EQ(r.stop_reason, "decay_cycles");
  EXPECT_EQ(r.decay_cycles, 5);
  // The fifth maximum after the release lies 5 damped periods on; it is confirmed once the tip has
  // fallen 1 % of the release displacement below it, acos(0.99) / 2 pi = 0.0225 of a period later.
  const double period = 1.0 / (10.0 * std::sqrt(1.0 - 0.02 * 0.02));
  const double decay =
      static_cast<double>(r.tip_displacement_m.size() - r.release_index) / r.sample_rate_hz;
  EXPECT_NEAR(decay, (5.0 + 0.0225) * period, 0.01 * period + 1.0 / r.sample_rate_hz);
}

TEST(Procedure, DecayStopsBelowTheAmplitudeAsked) {
  DemCase c = one_ball_on_beam();
  c.stop_amplitude_m = 0.5e-3;
  const DemRunResult r = run_dem_case(c);
  EXPECT_EQ(r.stop_reason, "stop_amplitude_m");
  // Cycle k's amplitude (from its minimum to its maximum) is about A0 exp(-zeta w_n (k - 1/4) T):
  // below half of A0 from (k - 1/4) T > ln 2 / (zeta w_n) = 0.5516 s = 5.52 T, the sixth cycle.
  EXPECT_EQ(r.decay_cycles, 6);
  // Without a stop rule it runs the whole decay_s.
  DemCase whole = one_ball_on_beam();
  whole.decay_s = 0.3;
  const DemRunResult w = run_dem_case(whole);
  EXPECT_EQ(w.stop_reason, "decay_s");
  EXPECT_EQ(w.tip_displacement_m.size() - w.release_index,
            static_cast<std::size_t>(0.3 * w.sample_rate_hz));
}

TEST(Procedure, EveryTimeCountsFromTheRecordsFirstSample) {
  DemCase c = one_ball_on_beam();
  c.decay_s = 0.1;
  c.snapshot_interval_s = 0.01;
  const DemRunResult r = run_dem_case(c);
  // The record starts after settling (at most settle_max_s) and the ramp.
  EXPECT_GT(r.record_start_time_s, c.ramp_s);
  EXPECT_LE(r.record_start_time_s, c.settle_max_s + c.ramp_s + 2e-3);
  EXPECT_NEAR(r.release_time_s, static_cast<double>(r.release_index) / r.sample_rate_hz, 1e-9);
  EXPECT_NEAR(r.release_time_s, c.hold_max_s, 1.0 / r.sample_rate_hz);
  ASSERT_GT(r.snapshots.size(), 5u);
  EXPECT_NEAR(r.snapshots.front().time_s, 0.0, 1e-12);
  EXPECT_NEAR(r.snapshots[1].time_s, 0.01, r.time_step_s);  // a whole number of steps
  // The tip is held at the release displacement until the release, then swings from it.
  EXPECT_DOUBLE_EQ(r.tip_displacement_m[r.release_index - 1], 0.001);
  EXPECT_LT(r.tip_displacement_m[r.release_index + 20], 0.001);
}

TEST(Procedure, EnergyBalanceIsMeaningfulForEveryMotion) {
  // A shallow bed shaken by a prescribed container, and the same bed poured in a fixed one: before,
  // both reported 0 (the energy at the release of a poured bed is negative, and the container's
  // work was missing); now the books close to the integrator's first-order error and are not 0.
  DemCase c;
  c.count = 30;
  c.ball_diameter_m = 0.003;
  c.cavity_diameter_m = 0.014;
  c.cavity_depth_m = 0.02;
  c.cavity_axis = CavityAxis::kVibration;
  c.radius_m = 0.0;
  c.ball_ball = {0.7, 0.3};
  c.ball_wall = {0.7, 0.3};
  c.settle_max_s = 0.08;
  c.hold_min_s = 0.0;
  c.hold_max_s = 0.0;
  c.decay_s = 0.05;
  c.motion = ContainerMotion::kPrescribed;
  c.prescribed_amplitude_m = 1e-3;
  c.prescribed_frequency_hz = 60.0;  // 14 g
  const DemRunResult shaken = run_dem_case(c);
  EXPECT_GT(shaken.energy_balance_error, 0.0);
  EXPECT_LT(shaken.energy_balance_error, 0.03);
  const double work =
      shaken.energy.back().container_work_j - shaken.energy.front().container_work_j;
  EXPECT_GT(work, 1e-4);
  c.motion = ContainerMotion::kFixed;
  const DemRunResult fixed = run_dem_case(c);
  EXPECT_GT(fixed.energy_balance_error, 0.0);
  EXPECT_LT(fixed.energy_balance_error, 0.05);
}

TEST(Procedure, ASavedSettledBedGivesTheRunInOneGo) {
  DemCase c = one_ball_on_beam();
  c.count = 12;
  c.release_displacement_m = 0.004;  // the balls rattle
  c.decay_s = 0.15;
  const DemRunResult whole = run_dem_case(c);
  const BedPhase settled = settle_bed(c);
  const auto file = std::filesystem::temp_directory_path() / "damprig_procedure_test_settled.h5";
  save_bed_state(file, settled.bed);
  const BedState loaded = load_bed_state(file);
  EXPECT_EQ(loaded.stage, BedStage::kSettled);
  const DemRunResult parts = record_release(c, ramp_bed(c, loaded).bed);
  ASSERT_EQ(parts.tip_displacement_m.size(), whole.tip_displacement_m.size());
  for (std::size_t k = 0; k < whole.tip_displacement_m.size(); ++k) {
    ASSERT_EQ(parts.tip_displacement_m[k], whole.tip_displacement_m[k]) << k;
  }
  EXPECT_EQ(parts.release_index, whole.release_index);
  EXPECT_EQ(parts.energy_balance_error, whole.energy_balance_error);
  // The same bed released with other contact parameters damps differently.
  DemCase softer = c;
  softer.ball_ball.restitution = 0.3;
  softer.ball_wall.restitution = 0.3;
  const DemRunResult other = record_release(softer, ramp_bed(softer, loaded).bed);
  EXPECT_NE(other.tip_displacement_m.back(), whole.tip_displacement_m.back());
  // A bed of other balls is refused, naming the case.
  DemCase more = c;
  more.count = 13;
  more.source = "more.toml";
  try {
    ramp_bed(more, loaded);
    ADD_FAILURE() << "a 12-ball bed was accepted for a 13-ball case";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("more.toml"), std::string::npos) << e.what();
  }
}

// A bed saved in one cavity does not run in another: a ball outside the case's cavity is refused
// naming the case, and so is a bed file whose saved geometry differs from the case's.
TEST(Procedure, ABedFromAnotherCavityIsRefused) {
  DemCase c = one_ball_on_beam();
  c.count = 12;
  const BedPhase settled = settle_bed(c);
  DemCase shallower = c;
  shallower.cavity_depth_m = 0.006;  // half as deep: balls now lie outside
  shallower.source = "shallow.toml";
  try {
    ramp_bed(shallower, settled.bed);
    ADD_FAILURE() << "a bed was run in a cavity half as deep";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("shallow.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("beyond the case's cavity"), std::string::npos) << m;
  }
  BedState moved = settled.bed;
  moved.balls[3].position_m += Eigen::Vector3d(0.0, 0.05, 0.0);  // 5 cm to the side
  EXPECT_THROW(ramp_bed(c, moved), Error);
  EXPECT_NO_THROW(ramp_bed(c, settled.bed));
  // The saved attributes against the case.
  const std::map<std::string, BedAttribute> saved{{"cavity_depth_m", 0.016}, {"radius_m", 0.0}};
  try {
    check_bed_geometry(c, saved, "bed.h5");
    ADD_FAILURE() << "a bed saved 16 mm deep was accepted for a 12 mm cavity";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bed.h5: the bed was saved with cavity_depth_m = 0.016"), std::string::npos)
        << m;
  }
  EXPECT_NO_THROW(check_bed_geometry(c, {{"cavity_depth_m", 0.012}}, "bed.h5"));
}

// The hold keeps the container at rest, which skips the sum of the wall forces (a container at
// rest does no work); the release onto the SDOF beam must start from the force of the held bed, as
// a bed saved at the release and restored does.
TEST(Procedure, ABedSavedAtTheReleaseGivesTheDecayOfTheRunInOneGo) {
  DemCase c = one_ball_on_beam();
  c.count = 12;
  c.settle_max_s = 0.1;  // the balls have landed
  c.decay_s = 0.05;
  const BedPhase ramped = ramp_bed(c, settle_bed(c).bed);
  BedState at_release;
  const DemRunResult whole = record_release(c, ramped.bed, {}, &at_release);
  ASSERT_EQ(at_release.stage, BedStage::kAtRelease);
  ASSERT_FALSE(at_release.walls.empty());  // the bed rests on the walls
  const DemRunResult resumed = record_release(c, at_release);
  ASSERT_GT(resumed.tip_displacement_m.size(), 10u);
  ASSERT_EQ(whole.tip_displacement_m.size() - whole.release_index,
            resumed.tip_displacement_m.size() - resumed.release_index);
  for (std::size_t k = 0; k + resumed.release_index < resumed.tip_displacement_m.size(); ++k) {
    ASSERT_EQ(resumed.tip_displacement_m[resumed.release_index + k],
              whole.tip_displacement_m[whole.release_index + k])
        << k;
  }
}

TEST(Procedure, RampIsRefusedOnlyWhereTheBeamIsDisplaced) {
  DemCase c = one_ball_on_beam();
  c.ramp_s = 0.0;
  EXPECT_THROW(validate_dem_case(c), Error);  // a jump of the tip: refused
  c.release_displacement_m = 0.0;
  EXPECT_NO_THROW(validate_dem_case(c));
  c.motion = ContainerMotion::kFixed;
  c.release_displacement_m = 0.004;
  EXPECT_NO_THROW(validate_dem_case(c));  // a fixed container is never displaced by the cam
  c.decay_cycles = 3;
  EXPECT_THROW(validate_dem_case(c), Error);  // cycles of a fixed container do not exist
  DemCase still = one_ball_on_beam();
  still.release_displacement_m = 0.0;
  still.stop_amplitude_m = 1e-4;
  EXPECT_THROW(validate_dem_case(still), Error);  // a beam never released has no cycles to count
}

// time_step_factor scales the step limit and the default step: the free fall of the validation case
// at twice the stable step takes half the steps and is still exact (velocity Verlet integrates a
// constant force exactly); beyond the factor, or a factor beyond 2, is refused.
TEST(Procedure, TimeStepFactorScalesTheStepAndItsLimit) {
  const DemCase c = free_fall();
  const double stable = case_time_step_s(c);
  DemCase coarse = c;
  coarse.time_step_factor = 2.0;
  EXPECT_EQ(case_time_step_s(coarse), 2.0 * stable);
  const DemRunResult fine = run_dem_case(c);
  const DemRunResult r = run_dem_case(coarse);
  EXPECT_EQ(r.time_step_s, 2.0 * fine.time_step_s);
  EXPECT_NEAR(static_cast<double>(r.steps), 0.5 * static_cast<double>(fine.steps), 1.0);
  const double t = static_cast<double>(r.steps) * r.time_step_s;
  EXPECT_NEAR(r.final_balls[0].position_m.z(), 0.008 - 0.5 * 9.81 * t * t, 1e-12);

  coarse.time_step_s = 2.01 * stable;
  EXPECT_THROW(case_time_step_s(coarse), Error);
  coarse.time_step_s = 1.99 * stable;
  EXPECT_EQ(case_time_step_s(coarse), 1.99 * stable);
  for (double factor : {0.0, 2.5, -1.0}) {
    DemCase bad = c;
    bad.time_step_factor = factor;
    EXPECT_THROW(validate_dem_case(bad), Error) << factor;
  }
}

// A validation ball thrown at 300 m/s sets the step: 1/20 of the Hertz contact time of a steel ball
// on a steel wall at twice its speed plus 1 m/s (2.87 (m^2 / (R E*^2 v))^(1/5), E* = E / 2 (1 -
// nu^2)), shorter than the 0.2 Rayleigh steps of the same ball at rest. (The bound knew only the
// beam's swing: the thrown ball's run lost 3 % of its energy to the coarse step, 1 % now.)
TEST(Procedure, AThrownBallSetsTheStepByItsImpact) {
  DemCase c = free_fall();
  const double at_rest = case_time_step_s(c);
  c.explicit_balls[0].velocity_m_s = {0.0, 0.0, -300.0};
  const double r = 0.0015, m = 7850.0 * 4.0 / 3.0 * kPi * r * r * r;
  const double e_star = 200e9 / (2.0 * (1.0 - 0.3 * 0.3));
  const double contact = 2.87 * std::pow(m * m / (r * e_star * e_star * 601.0), 0.2);
  EXPECT_NEAR(case_time_step_s(c), contact / 20.0, 1e-9 * contact);
  EXPECT_LT(case_time_step_s(c), 0.5 * at_rest);
}

// Cases whose every value is valid on its own but which no run can follow: moduli, densities and
// sizes near the limits of a double (no step, or a step longer than the samples), a beam too
// stiff for the step, a cam ramp faster than the impacts the step is chosen for, snapshots more
// often than samples, and a procedure of more steps than any machine runs. Each is refused before
// a step is taken, naming the file and the keys to look at; an ordinary case still gets its step.
TEST(Procedure, CasesNoStepCanFollowAreRefusedBeforeTheyRun) {
  DemCase c = one_ball_on_beam();
  c.source = "limits.toml";
  const double dt = case_time_step_s(c);
  EXPECT_GT(dt, 1e-8);
  EXPECT_LT(dt, 1e-6);
  const auto refused = [](const DemCase& bad, const std::string& why) {
    try {
      case_time_step_s(bad);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("limits.toml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  DemCase stiff = c;
  stiff.ball_material.youngs_modulus_pa = 1e308;
  refused(stiff, "stable time step of");
  DemCase light = c;
  light.ball_material.density_kg_m3 = 1e-300;
  refused(light, "stable time step of");
  DemCase soft = c;
  soft.ball_material.youngs_modulus_pa = 1e-300;
  soft.wall_material.youngs_modulus_pa = 1e-300;
  refused(soft, "output_interval_s");
  DemCase fast_beam = c;
  fast_beam.natural_frequency_hz = 1e6;  // 1e6 Hz against a step of ~1e-7 s: a few steps a period
  refused(fast_beam, "steps a period");
  DemCase shaker = free_fall();
  shaker.source = "limits.toml";
  shaker.motion = ContainerMotion::kPrescribed;
  shaker.prescribed_amplitude_m = 1e-6;
  shaker.prescribed_frequency_hz = 1e6;
  refused(shaker, "frequency_hz");
  DemCase endless = c;
  endless.decay_s = 1e9;
  refused(endless, "steps of");
  DemCase jerk = c;  // the cam's 1 mm in 0.1 ms: 16 m/s against impacts of 1.1 m/s
  jerk.ramp_s = 1e-4;
  refused(jerk, "ramp_s");
  DemCase ramped = c;  // just slower than pi d / 2 v_bound, v_bound = 2 omega_n d + 1 m/s
  ramped.ramp_s = 1.01 * kPi * 0.001 / (2.0 * (2.0 * 2.0 * kPi * 10.0 * 0.001 + 1.0));
  EXPECT_NO_THROW(case_time_step_s(ramped));
  DemCase photographer = c;
  photographer.snapshot_interval_s = 1e-5;
  refused(photographer, "snapshot_interval_s");
  DemCase swung = c;
  swung.release_displacement_m = 2.0;
  EXPECT_THROW(validate_dem_case(swung), Error);
  swung.release_displacement_m = -1e200;
  EXPECT_THROW(validate_dem_case(swung), Error);
}

}  // namespace
}  // namespace damprig::dem
