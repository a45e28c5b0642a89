// The neighbour list of the DEM: a cell grid over the balls' bounding box, the half list of the
// pairs that may touch before the next rebuild (each pair once, under the ball that owns it), the
// contact history of each pair carried over from one build to the next by the balls' ids, and for
// each ball all its pairs in the order of the other ball's id.
//
// Ownership: the ball of the smaller id owns a pair when the ids' sum is odd, the larger one when
// it is even, so that every ball owns about half of its pairs (with "the smaller id owns" the first
// balls would own all theirs and the threads' shares of the pair work would differ threefold).
// Storage follows "slots": the balls' order after the last cell sort, so that a thread's share of
// the balls is a slab of space. The arithmetic does not depend on the slots: every sum runs in the
// order of the ids.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "damprig/dem/bed_state.hpp"
#include "damprig/dem/contact_law.hpp"

namespace damprig::dem {

// R* and m* of a pair, fixed while the pair is listed.
struct PairConstants {
  double effective_radius_m;
  double effective_mass_kg;
};

// What a ball-ball contact does to one of its two balls at the last evaluation (zero while the
// pair is apart).
struct EndLoad {
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_nm = Eigen::Vector3d::Zero();
};

class NeighbourList {
 public:
  // Whether the ball with id a owns its pair with the ball with id b.
  static bool owns(int a, int b) { return a != b && ((a + b) % 2 == 1 ? a < b : a > b); }

  // Sorts the balls into cubic cells of the largest interaction range 2 r + skin (coarser when a
  // ball has strayed so far that the grid would outgrow the ball count) and returns the new order:
  // order[new slot] = old slot. The grid is kept for build().
  std::vector<int> sort_into_cells(const std::vector<Sphere>& balls, double skin_m);

  // Lists every pair closer than r_i + r_j + skin among `balls` (already in the order that
  // sort_into_cells returned), ids[slot] the ball's id, and carries each pair's history and contact
  // flag over from the previous build, found through old_slot_of_id (the slot each id had then).
  void build(const std::vector<Sphere>& balls,
             const std::vector<int>& ids,
             const std::vector<double>& mass_kg,
             double skin_m,
             const std::vector<int>& old_slot_of_id);

  // Pairs owned by slot i: start[i] .. start[i + 1]; the owner's slot (i again, so that the pair
  // pass can walk many rows as one run), the other ball's slot, id, constants, history and contact
  // flag (1 while touching).
  std::vector<int> start, owner, other, other_id;
  std::vector<PairConstants> constants;
  std::vector<ContactHistory> history;
  std::vector<char> touching;
  // Each slot's pairs by the other ball's id: incident[k] = 2 p + 1 where it owns pair p, 2 p where
  // the other ball does, for k in incident_start[i] .. incident_start[i + 1].
  std::vector<int> incident_start, incident;
  // The load on the ball of each incident entry, so that a ball sums its contacts' loads from one
  // contiguous run (zeros for the pairs apart) instead of from pairs all over the list; pair p
  // writes entries owner_end[p] (its owner's) and other_end[p].
  std::vector<EndLoad> end_load;
  std::vector<int> owner_end, other_end;

  // Bytes held by the list's arrays.
  double memory_bytes() const;

 private:
  double cell_ = 0.0;
  Eigen::Vector3d low_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Ones();
  std::vector<int> cell_start_;
  Eigen::Vector3i cell_of(const Eigen::Vector3d& x) const;
  int linear(const Eigen::Vector3i& c) const { return (c[2] * dims_[1] + c[1]) * dims_[0] + c[0]; }
};

}  // namespace damprig::dem
