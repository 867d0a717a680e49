// The quasi-static solver's stiffness assembly (core/src/stiffness_assembly.hpp): K and f summed body by body
// must be the matrix and forces of the contacts' blocks written out densely, exactly symmetric, the same to the
// bit at one thread and at two, and keep a released contact's entries (at zero) so the pattern does not change.
#define BOOST_TEST_MODULE stiffness_assembly
#include <boost/test/included/unit_test.hpp>

#include "../core/src/stiffness_assembly.hpp"

#include <omp.h>

#include <cstring>
#include <random>
#include <vector>

using namespace creepdem;

namespace {
constexpr int kBodies = 40;
constexpr int kWalls = 2;

struct Contacts {
  std::vector<ContactLink> links;
  std::vector<Mat3> kc;
  std::vector<Vec3> f0;
  std::vector<double> weight;
};

// Random contacts (fixed seed): between two bodies, between a body and a fixed sphere (no body), between a body
// and a loaded wall, and a fixed sphere against a loaded wall; the last body touches nothing. Stiffnesses are
// symmetric (a normal and a shear part, as the solver's linearisation gives); a quarter are released.
Contacts random_contacts() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), positive(0.5, 2);
  std::uniform_int_distribution<int> body(0, kBodies - 2), kind(0, 9), wall(0, kWalls - 1);
  const auto vec = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  Contacts c;
  for (int k = 0; k < 300; ++k) {
    ContactLink l;
    const int what = kind(rng);
    l.body_i = what == 9 ? -1 : body(rng);
    if (what < 6) {
      l.body_j = body(rng);
      if (l.body_j == l.body_i) l.body_j = (l.body_j + 1) % (kBodies - 1);
    } else if (what < 8) {
      l.body_j = -1;  // a fixed sphere
    } else {
      l.wall = wall(rng);
      l.wall_normal = vec().normalized();
    }
    l.arm_i = vec(), l.arm_j = vec();
    const Vec3 n = vec().normalized();
    c.kc.push_back(positive(rng) * n * n.transpose() + positive(rng) * (Mat3::Identity() - n * n.transpose()));
    c.f0.push_back(vec());
    c.weight.push_back(k % 4 == 3 ? 0.0 : 1.0);
    c.links.push_back(l);
  }
  return c;
}

// The same K and f written out densely, contact by contact, as the solver's equations define them.
void dense_reference(const Contacts& c, Eigen::MatrixXd& K, Eigen::VectorXd& f) {
  const int n = 6 * kBodies + kWalls;
  K.setZero(n, n);
  f.setZero(n);
  for (size_t k = 0; k < c.links.size(); ++k) {
    const ContactLink& l = c.links[k];
    const Mat3 kc = c.weight[k] * c.kc[k];
    const Vec3 f0 = c.weight[k] * c.f0[k];
    // Rows of the unknowns each side's contact point moves with.
    Eigen::MatrixXd gi = Eigen::MatrixXd::Zero(3, n), gj = Eigen::MatrixXd::Zero(3, n);
    if (l.body_i >= 0) gi.middleCols(6 * l.body_i, 6) = point_map(l.arm_i);
    if (l.body_j >= 0) gj.middleCols(6 * l.body_j, 6) = point_map(l.arm_j);
    if (l.wall >= 0) gj.col(6 * kBodies + l.wall) = l.wall_normal;
    const Eigen::MatrixXd g = gj - gi;  // the relative displacement d_j - d_i
    K += g.transpose() * kc * g;
    f += gi.transpose() * f0 - gj.transpose() * f0;
  }
}

void assemble(StiffnessAssembly& a, const Contacts& c, Eigen::VectorXd& f) {
  a.layout(kBodies, kWalls, c.links);
  a.assemble(c.links, c.kc, c.f0, c.weight, f);
}
}  // namespace

BOOST_AUTO_TEST_CASE(matches_the_dense_sum_of_every_contacts_blocks) {
  const Contacts c = random_contacts();
  StiffnessAssembly a;
  Eigen::VectorXd f;
  assemble(a, c, f);
  Eigen::MatrixXd K_ref;
  Eigen::VectorXd f_ref;
  dense_reference(c, K_ref, f_ref);
  const Eigen::MatrixXd K = Eigen::MatrixXd(a.matrix());
  BOOST_TEST(K.rows() == 6 * kBodies + kWalls);
  const double scale = K_ref.cwiseAbs().maxCoeff();
  BOOST_TEST(scale > 1.0);
  BOOST_TEST((K - K_ref).cwiseAbs().maxCoeff() <= 1e-13 * scale);
  BOOST_TEST((f - f_ref).cwiseAbs().maxCoeff() <= 1e-13 * f_ref.cwiseAbs().maxCoeff());
  // Exactly symmetric, entry for entry.
  const Eigen::SparseMatrix<double> Kt = a.matrix().transpose();
  BOOST_TEST((Eigen::SparseMatrix<double>(a.matrix()) - Kt).norm() == 0.0);
  // diagonal_entry points at each unknown's diagonal.
  for (int d = 0; d < K.rows(); ++d) {
    const int64_t e = a.diagonal_entry(d);
    BOOST_TEST(a.matrix().innerIndexPtr()[e] == d);
    BOOST_TEST(a.matrix().outerIndexPtr()[d] <= e);
    BOOST_TEST(e < a.matrix().outerIndexPtr()[d + 1]);
  }
}

BOOST_AUTO_TEST_CASE(released_contacts_keep_their_entries_at_zero) {
  Contacts c = random_contacts();
  StiffnessAssembly a;
  Eigen::VectorXd f;
  assemble(a, c, f);
  const Eigen::Index nnz = a.matrix().nonZeros();
  std::fill(c.weight.begin(), c.weight.end(), 0.0);
  a.assemble(c.links, c.kc, c.f0, c.weight, f);
  BOOST_TEST(a.matrix().nonZeros() == nnz);
  BOOST_TEST(Eigen::Map<const Eigen::VectorXd>(a.matrix().valuePtr(), nnz).cwiseAbs().maxCoeff() == 0.0);
  BOOST_TEST(f.cwiseAbs().maxCoeff() == 0.0);
  // A body with no contact still has its diagonal block (for the caller's regularisation there).
  const int lonely = kBodies - 1;
  BOOST_TEST(a.matrix().outerIndexPtr()[6 * lonely + 1] - a.matrix().outerIndexPtr()[6 * lonely] == 6);
}

BOOST_AUTO_TEST_CASE(the_same_bits_at_one_thread_and_at_two) {
  const Contacts c = random_contacts();
  const auto run = [&](int threads) {
    omp_set_num_threads(threads);
    StiffnessAssembly a;
    Eigen::VectorXd f;
    assemble(a, c, f);
    std::vector<double> bits(a.matrix().valuePtr(), a.matrix().valuePtr() + a.matrix().nonZeros());
    bits.insert(bits.end(), f.data(), f.data() + f.size());
    return bits;
  };
  const std::vector<double> one = run(1), two = run(2);
  BOOST_TEST_REQUIRE(one.size() == two.size());
  BOOST_TEST(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)) == 0);
}
