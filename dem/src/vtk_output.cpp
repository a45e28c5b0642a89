#include "damprig/dem/vtk_output.hpp"

#include <iomanip>
#include <ostream>
#include <sstream>

#include "damprig/core/error.hpp"
#include "damprig/core/output_file.hpp"

namespace damprig::dem {
namespace {

void write_vectors(std::ostream& out,
                   const char* name,
                   const std::vector<Sphere>& balls,
                   const Eigen::Vector3d Sphere::*member) {
  out << "    <DataArray type=\"Float64\" Name=\"" << name
      << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Sphere& b : balls) {
    const Eigen::Vector3d& v = b.*member;
    out << "     " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  }
  out << "    </DataArray>\n";
}

void write_snapshot(std::ostream& out, const Snapshot& s) {
  out << std::setprecision(10);
  const std::size_t n = s.balls.size();
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n <PolyData>\n";
  out << "  <FieldData>\n   <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
         "format=\"ascii\">"
      << s.time_s
      << "</DataArray>\n   <DataArray type=\"Float64\" Name=\"container_displacement_m\" "
         "NumberOfTuples=\"1\" "
      << "format=\"ascii\">" << s.container_displacement_m << "</DataArray>\n  </FieldData>\n";
  out << "  <Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n
      << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n   <Points>\n";
  write_vectors(out, "position_m", s.balls, &Sphere::position_m);
  out << "   </Points>\n   <PointData Scalars=\"radius_m\" Vectors=\"velocity_m_s\">\n";
  out << "    <DataArray type=\"Float64\" Name=\"radius_m\" format=\"ascii\">\n";
  for (const Sphere& b : s.balls) out << "     " << b.radius_m << '\n';
  out << "    </DataArray>\n";
  write_vectors(out, "velocity_m_s", s.balls, &Sphere::velocity_m_s);
  write_vectors(out, "angular_velocity_rad_s", s.balls, &Sphere::angular_velocity_rad_s);
  out << "   </PointData>\n   <Verts>\n    <DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out << "     " << i << '\n';
  out << "    </DataArray>\n    <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out << "     " << i + 1 << '\n';
  out << "    </DataArray>\n   </Verts>\n  </Piece>\n </PolyData>\n</VTKFile>\n";
}

}  // namespace

std::filesystem::path write_vtk_series(const std::filesystem::path& dir,
                                       const std::vector<Snapshot>& snapshots,
                                       const std::string& stem) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error)
    throw Error(damprig::detail::message(
        dir.string(), ": cannot create the folder (", error.message(), ")"));
  std::vector<std::string> names;
  for (std::size_t k = 0; k < snapshots.size(); ++k) {
    std::ostringstream name;
    name << stem << '_' << std::setw(6) << std::setfill('0') << k << ".vtp";
    names.push_back(name.str());
    damprig::write_file_atomically(dir / names.back(),
                                   [&](std::ostream& out) { write_snapshot(out, snapshots[k]); });
  }
  const std::filesystem::path collection = dir / (stem + ".pvd");
  damprig::write_file_atomically(collection, [&](std::ostream& out) {
    out << std::setprecision(10)
        << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n "
           "<Collection>\n";
    for (std::size_t k = 0; k < snapshots.size(); ++k) {
      out << "  <DataSet timestep=\"" << snapshots[k].time_s << "\" group=\"\" part=\"0\" file=\""
          << names[k] << "\"/>\n";
    }
    out << " </Collection>\n</VTKFile>\n";
  });
  return collection;
}

}  // namespace damprig::dem
