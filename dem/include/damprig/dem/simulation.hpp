// The soft-sphere DEM core: spheres, fixed walls (planes and the cavity's cylindrical side wall),
// body force, contacts with tangential history, velocity-Verlet integration.
//
// Frame: the simulation runs in the frame of the beam, which spins at Omega about `rotation_axis`
// through `rotation_centre_m`. Every ball feels its body acceleration (gravity), the centrifugal
// acceleration Omega^2 r_perp (its own distance from the axis) and the Coriolis acceleration
// -2 Omega x v.
// Container: all walls move together along `vibration_axis` by y(t): fixed (y = 0), prescribed
// (y = A sin 2 pi f t) or the mass of an equivalent SDOF oscillator m_e y'' + c_e y' + k_e y = F_walls,
// driven by the sum of the ball-wall contact forces.
// Contacts are found with a cell list (cells of the largest diameter), rebuilt every step.
//
// Status: the core of the bundled DEM (issue 4); rolling resistance, the full dissipation split and
// the case files, CLI and LIGGGHTS comparison come next.
//
// Integration: v(t + dt/2) = v(t) + a(t) dt/2; x(t + dt) = x(t) + v(t + dt/2) dt; forces at
// x(t + dt) with the half-step velocities; v(t + dt) = v(t + dt/2) + a(t + dt) dt/2; likewise for the
// spin. The time step is checked against stable_time_step_s() and a larger one is refused.
#pragma once

#include <Eigen/Core>
#include <map>
#include <utility>
#include <vector>

#include "damprig/dem/contact_law.hpp"

namespace damprig::dem {

struct Sphere {
  double radius_m = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();
};

// A plane wall through `point_m` whose unit normal points into the granular space.
struct PlaneWall {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

// The side wall of a cylindrical cavity (balls inside): axis through `point_m` along unit `axis`.
struct CylinderWall {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double radius_m = 0.0;
};

enum class ContainerMotion {
  kFixed,       // walls at rest
  kPrescribed,  // y = amplitude sin(2 pi frequency t)
  kSdof,        // m_e y'' + c_e y' + k_e y = F_walls . vibration_axis
};

struct ContainerSetup {
  ContainerMotion motion = ContainerMotion::kFixed;
  Eigen::Vector3d vibration_axis = Eigen::Vector3d::UnitZ();
  double amplitude_m = 0.0;            // prescribed
  double frequency_hz = 0.0;           // prescribed
  double mass_kg = 0.0943;             // m_e (SDOF); Els (2009): 0.0943 kg for beam plus container
  double stiffness_n_m = 0.0;          // k_e
  double damping_n_s_m = 0.0;          // c_e
  double initial_displacement_m = 0.0;  // y(0)
  double initial_velocity_m_s = 0.0;    // y'(0)
};

struct SimulationSetup {
  Material particle_material;
  Material wall_material;
  NormalModel model = NormalModel::kHertzMindlin;
  ContactProperties particle_particle;
  ContactProperties particle_wall;
  double reference_speed_m_s = 1.0;                      // linear law only
  Eigen::Vector3d body_acceleration_m_s2 = Eigen::Vector3d::Zero();
  std::vector<PlaneWall> planes;
  std::vector<CylinderWall> cylinders;
  // Rotating frame.
  double rotation_speed_rad_s = 0.0;
  Eigen::Vector3d rotation_axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d rotation_centre_m = Eigen::Vector3d::Zero();
  ContainerSetup container;
};

struct EnergyState {
  double translational_j = 0.0;
  double rotational_j = 0.0;
  double normal_elastic_j = 0.0;      // stored in the normal springs
  double tangential_elastic_j = 0.0;  // stored in the tangential springs
  double potential_j = 0.0;           // of the body and centrifugal forces, relative to the start
  double container_kinetic_j = 0.0;   // 1/2 m_e y'^2 (SDOF)
  double container_potential_j = 0.0;  // 1/2 k_e y^2 (SDOF)
  double container_damper_dissipated_j = 0.0;  // by c_e since the start
  double normal_damping_dissipated_j = 0.0;     // by the normal dashpots since the start
  double tangential_damping_dissipated_j = 0.0;  // by the tangential dashpots
  double friction_dissipated_j = 0.0;           // by Coulomb sliding
  double dissipated() const {
    return container_damper_dissipated_j + normal_damping_dissipated_j + tangential_damping_dissipated_j +
           friction_dissipated_j;
  }
  double total() const {
    return translational_j + rotational_j + normal_elastic_j + tangential_elastic_j + potential_j +
           container_kinetic_j + container_potential_j;
  }
};

class Simulation {
 public:
  Simulation(SimulationSetup setup, std::vector<Sphere> spheres);

  // The largest time step accepted: 0.2 of the Rayleigh step and 1/20 of the Hertz contact time at
  // `max_impact_speed_m_s` (or of the linear law's contact time), the smaller one [s].
  double stable_time_step_s(double max_impact_speed_m_s) const;

  // Advances `steps` steps of dt [s]; throws damprig::Error when dt exceeds the stable step.
  void run(double dt_s, long steps, double max_impact_speed_m_s = 2.0);

  const std::vector<Sphere>& spheres() const { return spheres_; }
  double time_s() const { return time_s_; }
  // Container displacement y [m] and velocity [m/s] along the vibration axis.
  double container_displacement_m() const { return y_; }
  double container_velocity_m_s() const { return y_dot_; }
  // Sum of the ball-wall contact forces on the container at the last evaluation [N] (world frame).
  Eigen::Vector3d wall_force_n() const { return wall_force_; }
  // Changes the container's motion from now on, keeping (or setting) its displacement and velocity:
  // the run procedure holds the tip, then releases it onto the SDOF beam.
  void set_container(const ContainerSetup& container, double displacement_m, double velocity_m_s);
  EnergyState energy() const;
  // Number of sphere-sphere and sphere-wall contacts at the last force evaluation.
  std::size_t contacts() const { return contact_count_; }

 private:
  struct Contact {
    Eigen::Vector3d tangential_spring_m = Eigen::Vector3d::Zero();
    double overlap_m = 0.0;
    double effective_radius_m = 0.0;
    double effective_mass_kg = 0.0;
    double tangential_stiffness = 0.0;
    bool touched = false;
  };
  using ContactKey = std::pair<int, int>;  // (i, j >= 0) sphere pair, (i, -1 - w) wall w

  void compute_forces(double dt_s);
  void update_container_kinematics(double t);
  Eigen::Vector3d body_acceleration(std::size_t i) const;
  void add_contact(int i, int j, const Eigen::Vector3d& normal, double overlap, const Eigen::Vector3d& relative_velocity,
                   double radius_i, double effective_radius, double effective_mass, const ContactLaw& law, double dt);

  SimulationSetup setup_;
  std::vector<Sphere> spheres_;
  std::vector<double> mass_, inertia_;
  std::vector<Eigen::Vector3d> force_, torque_;
  std::vector<Eigen::Vector3d> start_position_;
  ContactLaw particle_law_, wall_law_;
  std::map<ContactKey, Contact> contacts_;
  std::size_t contact_count_ = 0;
  double time_s_ = 0.0;
  double y_ = 0.0, y_dot_ = 0.0, damper_dissipated_ = 0.0;
  double normal_dissipated_ = 0.0, tangential_dissipated_ = 0.0, friction_dissipated_ = 0.0;
  Eigen::Vector3d wall_force_ = Eigen::Vector3d::Zero();
  std::vector<int> cell_order_, cell_start_;
};

}  // namespace damprig::dem
