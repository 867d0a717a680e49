#define BOOST_TEST_MODULE smoke
#include <boost/test/unit_test.hpp>
#include <creepdem/world.hpp>

BOOST_AUTO_TEST_CASE(particles_add) {
  creepdem::Particles p;
  p.add_sphere({0, 0, 0}, 1e-3, 2000, creepdem::kMortar);
  BOOST_TEST(p.size() == 1u);
  BOOST_TEST(p.mass[0] == 2000 * 4.0 / 3.0 * M_PI * 1e-9, boost::test_tools::tolerance(1e-12));
}
