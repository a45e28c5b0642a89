#include "damprig/dem/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "damprig/core/error.hpp"

namespace damprig::dem {
namespace {

std::size_t index(int i) { return static_cast<std::size_t>(i); }

}  // namespace

Eigen::Vector3i NeighbourList::cell_of(const Eigen::Vector3d& x) const {
  Eigen::Vector3i c;
  for (int d = 0; d < 3; ++d)
    c[d] = std::clamp(static_cast<int>(std::floor((x[d] - low_[d]) / cell_)), 0, dims_[d] - 1);
  return c;
}

std::vector<int> NeighbourList::sort_into_cells(const std::vector<Sphere>& balls, double skin) {
  const int n = static_cast<int>(balls.size());
  // Cubic cells of the largest interaction range over the balls' bounding box; coarser when a ball
  // has strayed so far that the grid would outgrow the ball count.
  double cell = 0.0;
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low;
  for (const Sphere& p : balls) {
    cell = std::max(cell, 2.0 * p.radius_m + skin);
    low = low.cwiseMin(p.position_m);
    high = high.cwiseMax(p.position_m);
  }
  DAMPRIG_CHECK(n == 0 || (low.allFinite() && high.allFinite()),
                "the balls' positions must be finite to sort them");
  Eigen::Vector3i dims = Eigen::Vector3i::Ones();
  if (n > 0) {
    // Counted in doubles: a ball far out (but finite) gives more cells than an int holds until the
    // cells have grown.
    while (true) {
      Eigen::Vector3d count;
      for (int d = 0; d < 3; ++d) count[d] = std::floor((high[d] - low[d]) / cell) + 1.0;
      if (count.prod() <= 8.0 * n + 64.0) {
        for (int d = 0; d < 3; ++d) dims[d] = std::max(1, static_cast<int>(count[d]));
        break;
      }
      cell *= 2.0;
    }
  }
  cell_ = cell;
  low_ = low;
  dims_ = dims;
  const int cells = dims_[0] * dims_[1] * dims_[2];
  cell_start_.assign(index(cells) + 1, 0);
  std::vector<int> cell_index(index(n));
  for (int i = 0; i < n; ++i) {
    cell_index[index(i)] = linear(cell_of(balls[index(i)].position_m));
    ++cell_start_[index(cell_index[index(i)]) + 1];
  }
  for (int c = 0; c < cells; ++c) cell_start_[index(c) + 1] += cell_start_[index(c)];
  // Storage in cell order, so that each thread's share of the balls is a slab of space and the
  // threads share data only across its faces. The arithmetic does not depend on this order: it
  // follows the balls' ids (below).
  std::vector<int> order(index(n));  // new slot -> old slot
  {
    std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (int i = 0; i < n; ++i) order[index(fill[index(cell_index[index(i)])]++)] = i;
  }
  return order;
}

void NeighbourList::build(const std::vector<Sphere>& balls,
                          const std::vector<int>& ids,
                          const std::vector<double>& mass_kg,
                          double skin,
                          const std::vector<int>& old_slot_of_id) {
  const int n = static_cast<int>(balls.size());
  // Rows are sorted by the other ball's id, and the history carried over by merging the old and new
  // rows of each owner.
  const std::vector<int>& start_old = start;  // the previous build's, until replaced below
  const std::vector<int>& other_id_old = other_id;
  const std::vector<ContactHistory>& history_old = history;
  const std::vector<char>& touching_old = touching;
  const auto by_id = [&ids](int i, int j) { return ids[index(i)] < ids[index(j)]; };
  std::vector<int> new_start(index(n) + 1, 0), new_other;
  new_other.reserve(other.size() + 16);
  std::vector<int> row;
  for (int i = 0; i < n; ++i) {
    const Sphere& a = balls[index(i)];
    const Eigen::Vector3i home = cell_of(a.position_m);
    row.clear();
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i c = home + Eigen::Vector3i(dx, dy, dz);
          if ((c.array() < 0).any() || (c.array() >= dims_.array()).any()) continue;
          const int k = linear(c);
          for (int slot = cell_start_[index(k)]; slot < cell_start_[index(k) + 1]; ++slot) {
            const int j = slot;  // slots are in cell order
            if (!owns(ids[index(i)], ids[index(j)])) continue;
            const double reach = a.radius_m + balls[index(j)].radius_m + skin;
            if ((a.position_m - balls[index(j)].position_m).squaredNorm() < reach * reach)
              row.push_back(j);
          }
        }
      }
    }
    std::sort(row.begin(), row.end(), by_id);
    new_other.insert(new_other.end(), row.begin(), row.end());
    new_start[index(i) + 1] = static_cast<int>(new_other.size());
  }
  std::vector<ContactHistory> new_history(new_other.size());
  std::vector<char> new_touching(new_other.size(), 0);
  if (!start_old.empty()) {
    for (int i = 0; i < n; ++i) {
      const int was = old_slot_of_id[index(ids[index(i)])];
      int old = start_old[index(was)];
      const int old_end = start_old[index(was) + 1];
      for (int p = new_start[index(i)]; p < new_start[index(i) + 1]; ++p) {
        const int wanted = ids[index(new_other[index(p)])];
        while (old < old_end && other_id_old[index(old)] < wanted) ++old;
        if (old < old_end && other_id_old[index(old)] == wanted) {
          new_history[index(p)] = history_old[index(old)];
          new_touching[index(p)] = touching_old[index(old)];
        }
      }
    }
  }
  start = std::move(new_start);
  other = std::move(new_other);
  history = std::move(new_history);
  touching = std::move(new_touching);
  other_id.resize(other.size());
  owner.resize(other.size());
  constants.resize(other.size());
  for (int i = 0; i < n; ++i) {
    for (int p = start[index(i)]; p < start[index(i) + 1]; ++p) {
      const std::size_t j = index(other[index(p)]);
      owner[index(p)] = i;
      other_id[index(p)] = ids[j];
      const double ri = balls[index(i)].radius_m, rj = balls[j].radius_m;
      constants[index(p)] = {ri * rj / (ri + rj),
                             mass_kg[index(i)] * mass_kg[j] / (mass_kg[index(i)] + mass_kg[j])};
    }
  }
  // Each ball's contacts in the order of the other ball's id: p * 2 + 1 where it owns pair p, p * 2
  // where the other does.
  incident_start.assign(index(n) + 1, 0);
  for (int i = 0; i < n; ++i) {
    incident_start[index(i) + 1] += start[index(i) + 1] - start[index(i)];
    for (int p = start[index(i)]; p < start[index(i) + 1]; ++p)
      ++incident_start[index(other[index(p)]) + 1];
  }
  for (int i = 0; i < n; ++i) incident_start[index(i) + 1] += incident_start[index(i)];
  incident.assign(2 * other.size(), 0);
  std::vector<int> partner(incident.size());
  {
    std::vector<int> fill(incident_start.begin(), incident_start.end() - 1);
    for (int i = 0; i < n; ++i) {
      for (int p = start[index(i)]; p < start[index(i) + 1]; ++p) {
        const int j = other[index(p)];
        const int at_i = fill[index(i)]++, at_j = fill[index(j)]++;
        incident[index(at_i)] = 2 * p + 1;
        partner[index(at_i)] = ids[index(j)];
        incident[index(at_j)] = 2 * p;
        partner[index(at_j)] = ids[index(i)];
      }
    }
    std::vector<std::pair<int, int>> entries;
    for (int i = 0; i < n; ++i) {
      entries.clear();
      for (int k = incident_start[index(i)]; k < incident_start[index(i) + 1]; ++k)
        entries.emplace_back(partner[index(k)], incident[index(k)]);
      std::sort(entries.begin(), entries.end());
      for (std::size_t k = 0; k < entries.size(); ++k)
        incident[index(incident_start[index(i)]) + k] = entries[k].second;
    }
  }
  owner_end.assign(other.size(), 0);
  other_end.assign(other.size(), 0);
  for (std::size_t k = 0; k < incident.size(); ++k) {
    const std::size_t p = index(incident[k] / 2);
    (incident[k] % 2 == 1 ? owner_end : other_end)[p] = static_cast<int>(k);
  }
  // The loads of the touching pairs are all recomputed by the force pass that follows every build.
  end_load.assign(incident.size(), EndLoad{});
}

double NeighbourList::memory_bytes() const {
  const auto bytes = [](const auto& v) { return static_cast<double>(v.capacity() * sizeof(v[0])); };
  return bytes(start) + bytes(owner) + bytes(other) + bytes(other_id) + bytes(constants) +
         bytes(history) + bytes(touching) + bytes(end_load) + bytes(owner_end) + bytes(other_end) +
         bytes(incident_start) + bytes(incident) + bytes(cell_start_);
}

}  // namespace damprig::dem
