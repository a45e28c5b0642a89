// Diagnostics of a bed as functions over a read-only view of it: its state (bed_state.hpp) and the
// setup that gives the balls' masses, the contact laws and the frame: of a running simulation (its
// state and setup), or of a saved bed file without running anything. The simulation does not
// depend on them.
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

// The same of a running simulation's bed.
EnergyState bed_energy(const Simulation& sim);
double granular_temperature_j(const Simulation& sim);

}  // namespace damprig::dem
