// ContactLaw::update_block against ContactLaw::update, the law the single-contact tests validate
// (simulation_test.cpp: restitution, contact time, LIGGGHTS): a block of contacts must give, for
// each contact, the same bits as that contact updated alone, in every branch of the law (a new
// contact, a sticking one, a sliding one, a spring turned by more than the series covers, a spring
// whose squared length underflows), for both normal models and for blocks of every fill; without
// the energy books (update_block_without_books) the same forces and springs.
#include "damprig/dem/contact_law.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>
#include <vector>

namespace damprig::dem {
namespace {

struct Case {
  ContactKinematics in;
  ContactHistory history;
};

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

// Contacts of 3 mm steel balls at dt = 2.5e-7 s in the regimes the law branches on.
std::vector<Case> contacts(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Case> out;
  for (int k = 0; k < 200; ++k) {
    Case c;
    const Eigen::Vector3d n = random_unit(rng);
    c.in.normal = n;
    c.in.overlap_m = 1e-7 + 4e-6 * u(rng);
    c.in.relative_velocity_m_s = (0.5 * u(rng)) * random_unit(rng);
    c.in.relative_spin_rad_s = (100.0 * u(rng)) * random_unit(rng);
    c.in.effective_radius_m = 0.75e-3;
    c.in.effective_mass_kg = 0.5 * 1.11e-4;
    c.in.time_step_s = 2.5e-7;
    // The spring: none, small (sticks), large (slides), far out of the tangent plane (the exact
    // rotation), a little out of it (the series), or so small that its squared length underflows.
    Eigen::Vector3d t = random_unit(rng);
    t -= t.dot(n) * n;
    t.normalize();
    switch (k % 6) {
      case 0:
        break;
      case 1:
        c.history.tangential_spring_m = 1e-9 * u(rng) * t;
        break;
      case 2:
        c.history.tangential_spring_m = 1e-5 * (1.0 + u(rng)) * t;
        break;
      case 3:
        c.history.tangential_spring_m = 1e-7 * (t + (0.1 + u(rng)) * n);
        break;
      case 4:  // the series' second term matters (x ~ 1e-7)
        c.history.tangential_spring_m = 1e-7 * (t + (2e-4 + 1e-4 * u(rng)) * n);
        break;
      default:
        c.history.tangential_spring_m = 1e-170 * t;
        break;
    }
    c.history.tangential_stiffness_n_m = 1e6 * u(rng);
    c.history.overlap_m = c.in.overlap_m;
    out.push_back(c);
  }
  return out;
}

void expect_same_bits(double block, double single, const char* what, std::size_t k) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(block), std::bit_cast<std::uint64_t>(single))
      << what << " of contact " << k << ": " << block << " against " << single;
}

// books false: update_block_without_books, whose forces and springs must be the same bits and
// whose dissipation is not computed.
void check_blocks(const ContactLaw& law,
                  const std::vector<Case>& cases,
                  int fill,
                  bool books = true) {
  ASSERT_TRUE(law.blockable());
  for (std::size_t first = 0; first < cases.size(); first += static_cast<std::size_t>(fill)) {
    ContactBlock b;
    b.size = 0;
    for (std::size_t k = first; k < cases.size() && b.size < fill; ++k) {
      const Case& c = cases[k];
      const int i = b.size++;
      for (int x = 0; x < 3; ++x) {
        b.normal[x][i] = c.in.normal[x];
        b.velocity_m_s[x][i] = c.in.relative_velocity_m_s[x];
        b.spring_m[x][i] = c.history.tangential_spring_m[x];
      }
      b.overlap_m[i] = c.in.overlap_m;
      b.effective_radius_m[i] = c.in.effective_radius_m;
      b.effective_mass_kg[i] = c.in.effective_mass_kg;
      b.tangential_stiffness_n_m[i] = c.history.tangential_stiffness_n_m;
    }
    if (books) {
      law.update_block(b, cases[first].in.time_step_s);
    } else {
      law.update_block_without_books(b, cases[first].in.time_step_s);
    }
    for (int i = 0; i < b.size; ++i) {
      const std::size_t k = first + static_cast<std::size_t>(i);
      ContactHistory h = cases[k].history;
      ContactResult r;
      law.update(cases[k].in, h, r);
      for (int x = 0; x < 3; ++x) {
        expect_same_bits(b.force_n[x][i], r.force_n[x], "force", k);
        expect_same_bits(
            b.tangential_force_n[x][i], r.tangential_force_n[x], "tangential force", k);
        expect_same_bits(b.spring_m[x][i], h.tangential_spring_m[x], "spring", k);
      }
      expect_same_bits(
          b.tangential_stiffness_n_m[i], h.tangential_stiffness_n_m, "tangential stiffness", k);
      if (!books) continue;
      expect_same_bits(b.normal_damping_j[i], r.normal_damping_j, "normal damping", k);
      expect_same_bits(b.tangential_damping_j[i], r.tangential_damping_j, "tangential damping", k);
      expect_same_bits(b.friction_j[i], r.friction_j, "friction", k);
      EXPECT_EQ(r.rolling_j, 0.0);
    }
  }
}

TEST(ContactBlock, EveryContactOfABlockHasTheBitsOfItsSingleUpdate) {
  const Material steel;
  const double e_star = effective_youngs_modulus(steel, steel),
               g_star = effective_shear_modulus(steel, steel);
  const std::vector<Case> cases = contacts(11);
  for (NormalModel model : {NormalModel::kHertzMindlin, NormalModel::kLinearSpringDashpot}) {
    for (double e : {0.3, 0.8, 1.0}) {
      for (double mu : {0.0, 0.3}) {
        const ContactLaw law(model, e_star, g_star, {e, mu, 0.0});
        for (int fill : {1, 3, ContactBlock::kCapacity}) {
          for (bool books : {true, false}) {
            SCOPED_TRACE(testing::Message()
                         << "model " << static_cast<int>(model) << " e " << e << " mu " << mu
                         << " fill " << fill << " books " << books);
            check_blocks(law, cases, fill, books);
          }
        }
      }
    }
  }
}

TEST(ContactBlock, TheCasesCoverSlidingStickingAndTheExactRotation) {
  // The comparison above means something only if the law took each branch.
  const Material steel;
  const ContactLaw law(NormalModel::kHertzMindlin,
                       effective_youngs_modulus(steel, steel),
                       effective_shear_modulus(steel, steel),
                       {0.8, 0.3, 0.0});
  int sliding = 0, sticking = 0, turned = 0;
  for (const Case& c : contacts(11)) {
    ContactHistory h = c.history;
    ContactResult r;
    law.update(c.in, h, r);
    sliding += r.friction_j != 0.0 ? 1 : 0;
    sticking += r.tangential_damping_j != 0.0 ? 1 : 0;
    const double length2 = c.history.tangential_spring_m.squaredNorm();
    const double along = c.history.tangential_spring_m.dot(c.in.normal);
    turned += length2 > 0.0 && !(along * along < 1e-6 * length2) ? 1 : 0;
  }
  EXPECT_GT(sliding, 20);
  EXPECT_GT(sticking, 20);
  EXPECT_GT(turned, 20);
}

TEST(ContactBlock, OnlyLawsWithoutRollingResistanceAreBlockable) {
  const Material steel;
  const double e_star = effective_youngs_modulus(steel, steel),
               g_star = effective_shear_modulus(steel, steel);
  EXPECT_TRUE(
      ContactLaw(
          NormalModel::kHertzMindlin, e_star, g_star, {0.8, 0.3, 0.1}, 1.0, RollingModel::kNone)
          .blockable());
  EXPECT_TRUE(ContactLaw(NormalModel::kHertzMindlin,
                         e_star,
                         g_star,
                         {0.8, 0.3, 0.0},
                         1.0,
                         RollingModel::kElasticPlastic)
                  .blockable());
  EXPECT_FALSE(ContactLaw(NormalModel::kHertzMindlin,
                          e_star,
                          g_star,
                          {0.8, 0.3, 0.1},
                          1.0,
                          RollingModel::kConstantTorque)
                   .blockable());
  EXPECT_FALSE(ContactLaw(NormalModel::kHertzMindlin,
                          e_star,
                          g_star,
                          {0.8, 0.3, 0.1},
                          1.0,
                          RollingModel::kElasticPlastic)
                   .blockable());
}

}  // namespace
}  // namespace damprig::dem
