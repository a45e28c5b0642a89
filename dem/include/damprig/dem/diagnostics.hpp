// Diagnostics of a bed as functions over a read-only view of it: its state (bed_state.hpp) and the
// setup that gives the balls' masses, the contact laws and the frame. Simulation::energy() and
// friends are these functions on the simulation's own state; a saved bed file can be examined the
// same way without running anything.
#pragma once

#include <cstddef>
#include <vector>

#include "damprig/dem/bed_state.hpp"
#include "damprig/dem/simulation.hpp"

namespace damprig::dem {

// The energy bookkeeping: kinetic, elastic (normal springs from the overlaps, tangential and
// rolling springs from the histories), potential of the body and centrifugal forces relative to the
// reference positions, the SDOF container's energies, and everything dissipated or worked so far.
EnergyState bed_energy(const BedState& bed, const SimulationSetup& setup);

// Granular temperature T_g = (1/N) sum 1/2 m_i |v_i - <v>|^2 [J] (dissertation eq. 2.5).
double granular_temperature_j(const std::vector<Sphere>& balls, const Material& particle_material);

// Ball-ball and ball-wall contacts (overlap > 0).
std::size_t contact_count(const BedState& bed);

// A ball's mass and moment of inertia (solid sphere) [kg, kg m^2].
double ball_mass_kg(double radius_m, const Material& material);

}  // namespace damprig::dem
