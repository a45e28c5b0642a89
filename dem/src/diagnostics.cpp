#include "damprig/dem/diagnostics.hpp"

#include <cmath>
#include <numbers>

namespace damprig::dem {

EnergyState bed_energy(const Simulation& sim) { return bed_energy(sim.state(), sim.setup()); }

double granular_temperature_j(const Simulation& sim) {
  return granular_temperature_j(sim.spheres(), sim.setup().particle_material);
}

EnergyState bed_energy(const BedState& bed, const SimulationSetup& setup) {
  EnergyState e;
  const Material& material = setup.particle_material;
  Eigen::Vector3d axis = setup.rotation_axis;
  axis.normalize();
  const auto perp2 = [&](const Eigen::Vector3d& x) {
    Eigen::Vector3d r = x - setup.rotation_centre_m;
    r -= r.dot(axis) * axis;
    return r.squaredNorm();
  };
  std::vector<double> mass(bed.balls.size());
  for (std::size_t i = 0; i < bed.balls.size(); ++i) {  // in id order
    const Sphere& b = bed.balls[i];
    const double m = ball_mass_kg(b.radius_m, material);
    mass[i] = m;
    const double inertia = 0.4 * m * b.radius_m * b.radius_m;
    e.translational_j += 0.5 * m * b.velocity_m_s.squaredNorm();
    e.rotational_j += 0.5 * inertia * b.angular_velocity_rad_s.squaredNorm();
    const Eigen::Vector3d& x0 = bed.reference_position_m[i];
    e.potential_j -= m * setup.body_acceleration_m_s2.dot(b.position_m - x0);
    if (setup.rotation_speed_rad_s != 0.0) {
      // Centrifugal potential -1/2 m Omega^2 r_perp^2 (the Coriolis force does no work).
      const double w2 = setup.rotation_speed_rad_s * setup.rotation_speed_rad_s;
      e.potential_j -= 0.5 * m * w2 * (perp2(b.position_m) - perp2(x0));
    }
    const DissipationRecord& d = bed.dissipated_j[i];
    for (int part = 0; part < 2; ++part) {
      Dissipation& to = part == 0 ? e.ball_ball : e.ball_wall;
      const double* from = d.data() + 4 * part;
      to.normal_damping_j += from[0];
      to.tangential_damping_j += from[1];
      to.friction_j += from[2];
      to.rolling_j += from[3];
    }
  }
  if (setup.container.motion == ContainerMotion::kSdof) {
    e.container_kinetic_j =
        0.5 * setup.container.mass_kg * bed.container_velocity_m_s * bed.container_velocity_m_s;
    e.container_potential_j = 0.5 * setup.container.stiffness_n_m * bed.container_displacement_m *
                              bed.container_displacement_m;
  }
  e.container_damper_dissipated_j = bed.container_damper_dissipated_j;
  e.container_work_j = bed.container_work_j;
  const auto law_with = [&](const Material& other, const ContactProperties& p) {
    return ContactLaw(setup.model,
                      effective_youngs_modulus(material, other),
                      effective_shear_modulus(material, other),
                      p,
                      setup.reference_speed_m_s,
                      setup.rolling);
  };
  const ContactLaw particle_law = law_with(material, setup.particle_particle);
  const ContactLaw wall_law = law_with(setup.wall_material, setup.particle_wall);
  const auto stored =
      [&e](const ContactHistory& c, const ContactLaw& law, double r_eff, double m_eff) {
        if (c.overlap_m <= 0.0) return;
        e.normal_elastic_j += law.normal_elastic_energy(c.overlap_m, r_eff, m_eff);
        e.tangential_elastic_j +=
            0.5 * c.tangential_stiffness_n_m * c.tangential_spring_m.squaredNorm();
        if (c.rolling_stiffness_nm_rad > 0.0) {
          e.rolling_elastic_j +=
              0.5 * c.rolling_torque_nm.squaredNorm() / c.rolling_stiffness_nm_rad;
        }
      };
  for (const PairHistory& p : bed.pairs) {
    const std::size_t i = static_cast<std::size_t>(p.first), j = static_cast<std::size_t>(p.second);
    const double ri = bed.balls[i].radius_m, rj = bed.balls[j].radius_m;
    stored(p.history, particle_law, ri * rj / (ri + rj), mass[i] * mass[j] / (mass[i] + mass[j]));
  }
  for (const WallHistory& w : bed.walls) {
    const std::size_t i = static_cast<std::size_t>(w.ball);
    stored(w.history, wall_law, bed.balls[i].radius_m, mass[i]);
  }
  return e;
}

double granular_temperature_j(const std::vector<Sphere>& balls, const Material& material) {
  if (balls.empty()) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Sphere& b : balls) mean += b.velocity_m_s;
  mean /= static_cast<double>(balls.size());
  double sum = 0.0;
  for (const Sphere& b : balls)
    sum += 0.5 * ball_mass_kg(b.radius_m, material) * (b.velocity_m_s - mean).squaredNorm();
  return sum / static_cast<double>(balls.size());
}

std::size_t contact_count(const BedState& bed) { return bed.pairs.size() + bed.walls.size(); }

}  // namespace damprig::dem
