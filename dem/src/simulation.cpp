#include "damprig/dem/simulation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "damprig/reduce/error.hpp"

namespace damprig::dem {
namespace {

ContactLaw make_law(const SimulationSetup& s, const Material& other, const ContactProperties& properties) {
  return ContactLaw(s.model, effective_youngs_modulus(s.particle_material, other),
                    effective_shear_modulus(s.particle_material, other), properties, s.reference_speed_m_s);
}

}  // namespace

Simulation::Simulation(SimulationSetup setup, std::vector<Sphere> spheres)
    : setup_(std::move(setup)),
      spheres_(std::move(spheres)),
      particle_law_(make_law(setup_, setup_.particle_material, setup_.particle_particle)),
      wall_law_(make_law(setup_, setup_.wall_material, setup_.particle_wall)) {
  for (const Sphere& s : spheres_) {
    DAMPRIG_CHECK(s.radius_m > 0.0, "sphere radius ", s.radius_m, " m must be positive");
    const double m = setup_.particle_material.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius_m, 3);
    mass_.push_back(m);
    inertia_.push_back(0.4 * m * s.radius_m * s.radius_m);
    start_position_.push_back(s.position_m);
  }
  for (auto& p : setup_.planes) p.normal.normalize();
  for (auto& c : setup_.cylinders) c.axis.normalize();
  setup_.rotation_axis.normalize();
  setup_.container.vibration_axis.normalize();
  if (setup_.container.motion == ContainerMotion::kSdof) {
    DAMPRIG_CHECK(setup_.container.mass_kg > 0.0, "container mass ", setup_.container.mass_kg, " kg must be positive");
    y_ = setup_.container.initial_displacement_m;
    y_dot_ = setup_.container.initial_velocity_m_s;
  }
  update_container_kinematics(0.0);
  force_.assign(spheres_.size(), Eigen::Vector3d::Zero());
  torque_.assign(spheres_.size(), Eigen::Vector3d::Zero());
  compute_forces(0.0);
}

void Simulation::set_container(const ContainerSetup& container, double displacement_m, double velocity_m_s) {
  setup_.container = container;
  setup_.container.vibration_axis.normalize();
  y_ = displacement_m;
  y_dot_ = velocity_m_s;
}

void Simulation::update_container_kinematics(double t) {
  if (setup_.container.motion != ContainerMotion::kPrescribed) return;
  const double w = 2.0 * std::numbers::pi * setup_.container.frequency_hz;
  y_ = setup_.container.amplitude_m * std::sin(w * t);
  y_dot_ = setup_.container.amplitude_m * w * std::cos(w * t);
}

Eigen::Vector3d Simulation::body_acceleration(std::size_t i) const {
  Eigen::Vector3d a = setup_.body_acceleration_m_s2;
  const double omega = setup_.rotation_speed_rad_s;
  if (omega != 0.0) {
    const Eigen::Vector3d& axis = setup_.rotation_axis;
    Eigen::Vector3d r = spheres_[i].position_m - setup_.rotation_centre_m;
    r -= r.dot(axis) * axis;
    a += omega * omega * r - 2.0 * omega * axis.cross(spheres_[i].velocity_m_s);
  }
  return a;
}

double Simulation::stable_time_step_s(double max_impact_speed_m_s) const {
  double smallest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const double r = spheres_[i].radius_m;
    const double rayleigh = 0.2 * rayleigh_time_step_s(r, setup_.particle_material);
    // Against a wall: R* = r, m* = m, the stiffest and fastest contact of this sphere.
    double contact = 0.0;
    if (setup_.model == NormalModel::kHertzMindlin) {
      contact = wall_law_.hertz_contact_time_s(r, mass_[i], max_impact_speed_m_s);
    } else {
      const auto c = wall_law_.at(1e-12, r, mass_[i]);
      contact = std::numbers::pi * std::sqrt(mass_[i] / c.normal_stiffness);
    }
    smallest = std::min({smallest, rayleigh, contact / 20.0});
  }
  return smallest;
}

void Simulation::add_contact(int i, int j, const Eigen::Vector3d& n, double overlap, const Eigen::Vector3d& v_rel,
                             double radius_i, double r_eff, double m_eff, const ContactLaw& law, double dt) {
  Contact& c = contacts_[{i, j}];
  // Spring energy at the end of the previous step, with its stiffness then.
  const double stored_before = 0.5 * c.tangential_stiffness * c.tangential_spring_m.squaredNorm();
  c.touched = true;
  c.overlap_m = overlap;
  c.effective_radius_m = r_eff;
  c.effective_mass_kg = m_eff;
  const ContactCoefficients k = law.at(overlap, r_eff, m_eff);
  c.tangential_stiffness = k.tangential_stiffness;
  const double v_n = v_rel.dot(n);  // separation rate (negative while approaching)
  const double normal_force = k.normal_stiffness * overlap - k.normal_damping * v_n;
  const Eigen::Vector3d v_t = v_rel - v_n * n;
  // Keep the spring in the current tangent plane (rotate it, preserving its length), then extend it.
  Eigen::Vector3d& spring = c.tangential_spring_m;
  const double length = spring.norm();
  spring -= spring.dot(n) * n;
  if (spring.norm() > 0.0) spring *= length / spring.norm();
  spring += v_t * dt;
  Eigen::Vector3d tangential = -k.tangential_stiffness * spring - k.tangential_damping * v_t;
  const double limit = law.friction() * std::abs(normal_force);
  const bool sliding = tangential.norm() > limit;
  if (sliding) {
    tangential *= limit / tangential.norm();  // the spring follows the Coulomb force
    spring = k.tangential_stiffness > 0.0 ? Eigen::Vector3d(-(tangential + k.tangential_damping * v_t) / k.tangential_stiffness)
                                          : Eigen::Vector3d::Zero();
  }
  // Dissipation: the normal dashpot's power; in the tangent plane, the work of the tangential force
  // on the relative motion that the spring did not store (dashpot while sticking, Coulomb sliding).
  normal_dissipated_ += k.normal_damping * v_n * v_n * dt;
  const double stored_after = 0.5 * k.tangential_stiffness * spring.squaredNorm();
  const double lost = -tangential.dot(v_t) * dt - (stored_after - stored_before);
  (sliding ? friction_dissipated_ : tangential_dissipated_) += lost;
  const Eigen::Vector3d f = normal_force * n + tangential;
  force_[static_cast<std::size_t>(i)] += f;
  torque_[static_cast<std::size_t>(i)] += (-radius_i * n).cross(tangential);
  if (j >= 0) {
    force_[static_cast<std::size_t>(j)] -= f;
    torque_[static_cast<std::size_t>(j)] += (-spheres_[static_cast<std::size_t>(j)].radius_m * n).cross(tangential);
  }
  ++contact_count_;
}

void Simulation::compute_forces(double dt) {
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    force_[i] = mass_[i] * body_acceleration(i);
    torque_[i].setZero();
  }
  for (auto& [key, c] : contacts_) c.touched = false;
  contact_count_ = 0;
  wall_force_.setZero();
  const Eigen::Vector3d wall_offset = y_ * setup_.container.vibration_axis;
  const Eigen::Vector3d wall_velocity = y_dot_ * setup_.container.vibration_axis;
  const int n = static_cast<int>(spheres_.size());

  // Cell list: cubic cells of the largest diameter over the particles' bounding box.
  double cell = 0.0;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low;
  for (const Sphere& p : spheres_) {
    cell = std::max(cell, 2.0 * p.radius_m);
    low = low.cwiseMin(p.position_m);
    high = high.cwiseMax(p.position_m);
  }
  Eigen::Vector3i dims = Eigen::Vector3i::Ones();
  if (n > 0) {
    for (int d = 0; d < 3; ++d) dims[d] = std::max(1, static_cast<int>(std::floor((high[d] - low[d]) / cell)) + 1);
  }
  const auto cell_of = [&](const Eigen::Vector3d& x) {
    Eigen::Vector3i c;
    for (int d = 0; d < 3; ++d) c[d] = std::clamp(static_cast<int>(std::floor((x[d] - low[d]) / cell)), 0, dims[d] - 1);
    return c;
  };
  const auto linear = [&](const Eigen::Vector3i& c) { return (c[2] * dims[1] + c[1]) * dims[0] + c[0]; };
  const int cells = dims[0] * dims[1] * dims[2];
  cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  std::vector<int> cell_index(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    cell_index[static_cast<std::size_t>(i)] = linear(cell_of(spheres_[static_cast<std::size_t>(i)].position_m));
    ++cell_start_[static_cast<std::size_t>(cell_index[static_cast<std::size_t>(i)]) + 1];
  }
  for (int c = 0; c < cells; ++c) cell_start_[static_cast<std::size_t>(c) + 1] += cell_start_[static_cast<std::size_t>(c)];
  cell_order_.assign(static_cast<std::size_t>(n), 0);
  {
    std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (int i = 0; i < n; ++i) cell_order_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_index[static_cast<std::size_t>(i)])]++)] = i;
  }

  for (int i = 0; i < n; ++i) {
    const Sphere& a = spheres_[static_cast<std::size_t>(i)];
    const Eigen::Vector3i home = cell_of(a.position_m);
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i c = home + Eigen::Vector3i(dx, dy, dz);
          if ((c.array() < 0).any() || (c.array() >= dims.array()).any()) continue;
          const int k = linear(c);
          for (int slot = cell_start_[static_cast<std::size_t>(k)]; slot < cell_start_[static_cast<std::size_t>(k) + 1]; ++slot) {
            const int j = cell_order_[static_cast<std::size_t>(slot)];
            if (j <= i) continue;
            const Sphere& b = spheres_[static_cast<std::size_t>(j)];
            const Eigen::Vector3d d = a.position_m - b.position_m;
            const double distance = d.norm();
            const double overlap = a.radius_m + b.radius_m - distance;
            if (overlap <= 0.0) continue;
            const Eigen::Vector3d normal = d / distance;  // from b to a
            const Eigen::Vector3d v_rel = a.velocity_m_s - b.velocity_m_s +
                                          a.angular_velocity_rad_s.cross(-a.radius_m * normal) -
                                          b.angular_velocity_rad_s.cross(b.radius_m * normal);
            const double r_eff = a.radius_m * b.radius_m / (a.radius_m + b.radius_m);
            const double m_eff = mass_[static_cast<std::size_t>(i)] * mass_[static_cast<std::size_t>(j)] /
                                 (mass_[static_cast<std::size_t>(i)] + mass_[static_cast<std::size_t>(j)]);
            add_contact(i, j, normal, overlap, v_rel, a.radius_m, r_eff, m_eff, particle_law_, dt);
          }
        }
      }
    }
    int wall = 0;
    const auto wall_contact = [&](const Eigen::Vector3d& normal, double overlap) {
      const Eigen::Vector3d before = force_[static_cast<std::size_t>(i)];
      const Eigen::Vector3d v_rel = a.velocity_m_s - wall_velocity + a.angular_velocity_rad_s.cross(-a.radius_m * normal);
      add_contact(i, -1 - wall, normal, overlap, v_rel, a.radius_m, a.radius_m, mass_[static_cast<std::size_t>(i)],
                  wall_law_, dt);
      wall_force_ -= force_[static_cast<std::size_t>(i)] - before;
    };
    for (const PlaneWall& p : setup_.planes) {
      const double overlap = a.radius_m - (a.position_m - p.point_m - wall_offset).dot(p.normal);
      if (overlap > 0.0) wall_contact(p.normal, overlap);
      ++wall;
    }
    for (const CylinderWall& c : setup_.cylinders) {
      Eigen::Vector3d radial = a.position_m - c.point_m - wall_offset;
      radial -= radial.dot(c.axis) * c.axis;
      const double rho = radial.norm();
      const double overlap = a.radius_m - (c.radius_m - rho);
      if (overlap > 0.0 && rho > 0.0) wall_contact(-radial / rho, overlap);  // normal points inwards
      ++wall;
    }
  }
  // Contacts that ended lose their history.
  for (auto it = contacts_.begin(); it != contacts_.end();) it = it->second.touched ? std::next(it) : contacts_.erase(it);
}

void Simulation::run(double dt, long steps, double max_impact_speed_m_s) {
  const double limit = stable_time_step_s(max_impact_speed_m_s);
  if (!(dt > 0.0) || dt > limit) {
    throw Error(damprig::detail::message("time step ", dt, " s exceeds the stability limit ", limit,
                                         " s (0.2 Rayleigh step, 1/20 of the contact time)"));
  }
  const ContainerSetup& box = setup_.container;
  const bool sdof = box.motion == ContainerMotion::kSdof;
  const auto container_acceleration = [&] {
    return (wall_force_.dot(box.vibration_axis) - box.damping_n_s_m * y_dot_ - box.stiffness_n_m * y_) / box.mass_kg;
  };
  for (long step = 0; step < steps; ++step) {
    for (std::size_t i = 0; i < spheres_.size(); ++i) {
      spheres_[i].velocity_m_s += 0.5 * dt * force_[i] / mass_[i];
      spheres_[i].angular_velocity_rad_s += 0.5 * dt * torque_[i] / inertia_[i];
      spheres_[i].position_m += dt * spheres_[i].velocity_m_s;
    }
    if (sdof) {
      y_dot_ += 0.5 * dt * container_acceleration();
      y_ += dt * y_dot_;
    }
    time_s_ += dt;
    update_container_kinematics(time_s_);
    compute_forces(dt);
    for (std::size_t i = 0; i < spheres_.size(); ++i) {
      spheres_[i].velocity_m_s += 0.5 * dt * force_[i] / mass_[i];
      spheres_[i].angular_velocity_rad_s += 0.5 * dt * torque_[i] / inertia_[i];
    }
    if (sdof) {
      const double half = y_dot_;
      y_dot_ += 0.5 * dt * container_acceleration();
      damper_dissipated_ += box.damping_n_s_m * half * half * dt;
    }
  }
}

EnergyState Simulation::energy() const {
  EnergyState e;
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    e.translational_j += 0.5 * mass_[i] * spheres_[i].velocity_m_s.squaredNorm();
    e.rotational_j += 0.5 * inertia_[i] * spheres_[i].angular_velocity_rad_s.squaredNorm();
    e.potential_j -= mass_[i] * setup_.body_acceleration_m_s2.dot(spheres_[i].position_m - start_position_[i]);
    if (setup_.rotation_speed_rad_s != 0.0) {
      // Centrifugal potential -1/2 m Omega^2 r_perp^2 (the Coriolis force does no work).
      const auto perp2 = [&](const Eigen::Vector3d& x) {
        Eigen::Vector3d r = x - setup_.rotation_centre_m;
        r -= r.dot(setup_.rotation_axis) * setup_.rotation_axis;
        return r.squaredNorm();
      };
      const double w2 = setup_.rotation_speed_rad_s * setup_.rotation_speed_rad_s;
      e.potential_j -= 0.5 * mass_[i] * w2 * (perp2(spheres_[i].position_m) - perp2(start_position_[i]));
    }
  }
  if (setup_.container.motion == ContainerMotion::kSdof) {
    e.container_kinetic_j = 0.5 * setup_.container.mass_kg * y_dot_ * y_dot_;
    e.container_potential_j = 0.5 * setup_.container.stiffness_n_m * y_ * y_;
    e.container_damper_dissipated_j = damper_dissipated_;
  }
  e.normal_damping_dissipated_j = normal_dissipated_;
  e.tangential_damping_dissipated_j = tangential_dissipated_;
  e.friction_dissipated_j = friction_dissipated_;
  for (const auto& [key, c] : contacts_) {
    const ContactLaw& law = key.second >= 0 ? particle_law_ : wall_law_;
    e.normal_elastic_j += law.normal_elastic_energy(c.overlap_m, c.effective_radius_m, c.effective_mass_kg);
    e.tangential_elastic_j += 0.5 * c.tangential_stiffness * c.tangential_spring_m.squaredNorm();
  }
  return e;
}

}  // namespace damprig::dem
