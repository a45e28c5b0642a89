// ParaView-readable snapshots of a DEM run: one VTK XML PolyData file (.vtp) per snapshot, the
// balls as points with radius_m, velocity_m_s and angular_velocity_rad_s, and a .pvd collection
// that orders them in time (open the .pvd in ParaView; a "Glyph" filter with sphere glyphs scaled
// by radius_m shows the balls). Frame: the beam's (docs/dem-case.md).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "damprig/dem/procedure.hpp"

namespace damprig::dem {

// Writes DIR/STEM_NNNNNN.vtp and DIR/STEM.pvd (each file atomically; DIR is created). Returns the
// .pvd path. Throws damprig::Error naming the file that cannot be written.
std::filesystem::path write_vtk_series(const std::filesystem::path& dir,
                                       const std::vector<Snapshot>& snapshots,
                                       const std::string& stem = "balls");

}  // namespace damprig::dem
