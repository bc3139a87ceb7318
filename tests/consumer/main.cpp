// Builds a small tank, runs a few steps and checks that the built-in plug-ins
// survived static linking.
#include <mpe/case.hpp>
#include <mpe/seabed_motion.hpp>
#include <mpe/solver.hpp>

#include <cstdio>

int main() {
  if (mpe::Registry<mpe::SeabedMotion>::instance().entries().size() < 4) return 3;
  mpe::Case c;
  c.depth = 0.04;
  c.l0 = 0.004;
  c.add_tank(0.0, 0.2, 0.08);
  mpe::Solver s(c);
  for (int k = 0; k < 10; ++k) s.step();
  std::printf("consumer: %zu particles, %ld steps, t = %.5f s\n", s.counts().total, s.steps(), s.time());
  return s.steps() == 10 ? 0 : 4;
}
