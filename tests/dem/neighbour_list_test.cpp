// The neighbour list against a naive search over all pairs: every pair within reach listed once,
// under its owner, rows and incident lists in id order, histories carried over by ids through a
// re-sort, and the edges (one ball, a ball that strayed far, every ball in one cell).
#include "damprig/dem/neighbour_list.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>

namespace damprig::dem {
namespace {

std::size_t at(int i) { return static_cast<std::size_t>(i); }

std::vector<Sphere> random_balls(int n, std::uint64_t seed, double box_m, double stray_m = 0.0) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, box_m), r(0.5e-3, 2e-3);
  std::vector<Sphere> balls(at(n));
  for (Sphere& b : balls) {
    b.radius_m = r(g);
    b.position_m = {u(g), u(g), u(g)};
  }
  if (stray_m > 0.0 && n > 0) balls.back().position_m.x() += stray_m;
  return balls;
}

// The list after sorting `balls` (permuted in place, ids following) and building.
struct Built {
  NeighbourList list;
  std::vector<Sphere> balls;
  std::vector<int> ids, slot_of_id;
};

void sort_and_build(Built& b, double skin, bool first = false) {
  const std::size_t n = b.balls.size();
  if (first) {
    b.ids.resize(n);
    b.slot_of_id.resize(n);
    for (std::size_t k = 0; k < n; ++k) b.ids[k] = b.slot_of_id[k] = static_cast<int>(k);
  }
  const std::vector<int> order = b.list.sort_into_cells(b.balls, skin);
  const std::vector<Sphere> balls = b.balls;
  const std::vector<int> ids = b.ids;
  const std::vector<int> old_slot_of_id = b.slot_of_id;
  for (std::size_t k = 0; k < n; ++k) {
    b.balls[k] = balls[at(order[k])];
    b.ids[k] = ids[at(order[k])];
  }
  for (std::size_t k = 0; k < n; ++k) b.slot_of_id[at(b.ids[k])] = static_cast<int>(k);
  b.list.build(b.balls, b.ids, std::vector<double>(n, 1e-4), skin, old_slot_of_id);
}

// The naive reference: every pair of ids within r_i + r_j + skin.
std::set<std::pair<int, int>> naive_pairs(const Built& b, double skin) {
  std::set<std::pair<int, int>> out;
  for (std::size_t i = 0; i < b.balls.size(); ++i) {
    for (std::size_t j = i + 1; j < b.balls.size(); ++j) {
      const double reach = b.balls[i].radius_m + b.balls[j].radius_m + skin;
      if ((b.balls[i].position_m - b.balls[j].position_m).squaredNorm() < reach * reach) {
        out.insert(std::minmax(b.ids[i], b.ids[j]));
      }
    }
  }
  return out;
}

void expect_matches_naive(const Built& b, double skin) {
  const NeighbourList& l = b.list;
  std::set<std::pair<int, int>> listed;
  for (std::size_t i = 0; i < b.balls.size(); ++i) {
    int previous = -1;
    for (int p = l.start[i]; p < l.start[i + 1]; ++p) {
      const int owner = b.ids[i], other = l.other_id[at(p)];
      EXPECT_EQ(other, b.ids[at(l.other[at(p)])]);
      EXPECT_EQ(l.owner[at(p)], static_cast<int>(i));  // the row's own slot
      EXPECT_TRUE(NeighbourList::owns(owner, other)) << owner << " " << other;
      EXPECT_GT(other, previous);  // rows in the other ball's id order
      previous = other;
      EXPECT_TRUE(listed.insert(std::minmax(owner, other)).second) << "pair listed twice";
    }
    // Each ball's incident list: all its pairs, in the other ball's id order.
    int last = -1;
    for (int k = l.incident_start[i]; k < l.incident_start[i + 1]; ++k) {
      const int entry = l.incident[at(k)];
      const int p = entry / 2;
      int owner_slot = 0;
      while (l.start[at(owner_slot) + 1] <= p) ++owner_slot;
      const int partner = entry % 2 == 1 ? l.other_id[at(p)] : b.ids[at(owner_slot)];
      EXPECT_EQ(entry % 2 == 1, owner_slot == static_cast<int>(i));
      EXPECT_GT(partner, last);
      last = partner;
    }
  }
  EXPECT_EQ(listed, naive_pairs(b, skin));
  EXPECT_EQ(l.incident.size(), 2 * l.other.size());
  // Each pair's two load slots are its two incident entries, and they start at zero.
  ASSERT_EQ(l.end_load.size(), l.incident.size());
  for (std::size_t p = 0; p < l.other.size(); ++p) {
    EXPECT_EQ(l.incident[at(l.owner_end[p])], 2 * static_cast<int>(p) + 1);
    EXPECT_EQ(l.incident[at(l.other_end[p])], 2 * static_cast<int>(p));
  }
  for (const EndLoad& e : l.end_load) EXPECT_TRUE(e.force_n.isZero(0.0) && e.torque_nm.isZero(0.0));
}

TEST(NeighbourList, ListsExactlyThePairsANaiveSearchFinds) {
  for (const auto& [n, box] :
       std::vector<std::pair<int, double>>{{200, 0.02}, {500, 0.015}, {50, 0.005}}) {
    Built b;
    b.balls = random_balls(n, static_cast<std::uint64_t>(n), box);
    sort_and_build(b, 3e-4, true);
    expect_matches_naive(b, 3e-4);
  }
}

TEST(NeighbourList, HandlesOneBallAStrayBallAndOneCell) {
  Built one;
  one.balls = random_balls(1, 1, 0.01);
  sort_and_build(one, 3e-4, true);
  EXPECT_TRUE(one.list.other.empty());
  // A ball 100 m away coarsens the grid instead of allocating 10^15 cells.
  Built stray;
  stray.balls = random_balls(300, 2, 0.02, 100.0);
  sort_and_build(stray, 3e-4, true);
  expect_matches_naive(stray, 3e-4);
  // Every ball within one cell's reach of every other.
  Built packed;
  packed.balls =
      random_balls(40, 3, 0.0005);  // 0.87 mm across at most, every reach at least 1.3 mm
  sort_and_build(packed, 3e-4, true);
  expect_matches_naive(packed, 3e-4);
  EXPECT_EQ(packed.list.other.size(), 40u * 39u / 2u);
}

TEST(NeighbourList, HistoriesFollowTheirPairsThroughAResort) {
  Built b;
  b.balls = random_balls(300, 4, 0.02);
  sort_and_build(b, 5e-4, true);
  // Mark every pair's history with its ids.
  for (std::size_t i = 0; i < b.balls.size(); ++i) {
    for (int p = b.list.start[i]; p < b.list.start[i + 1]; ++p) {
      b.list.history[at(p)].overlap_m = 1000.0 * b.ids[i] + b.list.other_id[at(p)];
      b.list.touching[at(p)] = 1;
    }
  }
  const std::size_t before = b.list.other.size();
  // Move the balls a little (less than the skin) and rebuild: the slots change, the histories
  // must stay with their pairs.
  std::mt19937_64 g(9);
  std::uniform_real_distribution<double> jitter(-1e-4, 1e-4);
  for (Sphere& s : b.balls) s.position_m += Eigen::Vector3d(jitter(g), jitter(g), jitter(g));
  sort_and_build(b, 5e-4);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < b.balls.size(); ++i) {
    for (int p = b.list.start[i]; p < b.list.start[i + 1]; ++p) {
      const double mark = b.list.history[at(p)].overlap_m;
      if (mark == 0.0) {
        EXPECT_EQ(b.list.touching[at(p)], 0);  // a new pair starts without history
        continue;
      }
      EXPECT_EQ(mark, 1000.0 * b.ids[i] + b.list.other_id[at(p)]);
      EXPECT_EQ(b.list.touching[at(p)], 1);
      ++kept;
    }
  }
  EXPECT_GT(kept, before / 2);
  expect_matches_naive(b, 5e-4);
}

}  // namespace
}  // namespace damprig::dem
