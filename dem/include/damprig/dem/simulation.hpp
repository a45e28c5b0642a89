// The soft-sphere DEM core: spheres, fixed walls (planes and the cavity's cylindrical side wall),
// body force, contacts with tangential history, velocity-Verlet integration.
//
// Status: the first building block of the bundled DEM (issue 4). Contacts are found by checking all
// pairs (O(N^2)): correct, and enough for the validation cases; neighbour lists, the rotating frame,
// the coupling to the SDOF beam and the full energy bookkeeping come next.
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
};

struct EnergyState {
  double translational_j = 0.0;
  double rotational_j = 0.0;
  double normal_elastic_j = 0.0;      // stored in the normal springs
  double tangential_elastic_j = 0.0;  // stored in the tangential springs
  double potential_j = 0.0;           // of the body force, relative to the start
  double total() const {
    return translational_j + rotational_j + normal_elastic_j + tangential_elastic_j + potential_j;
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
};

}  // namespace damprig::dem
