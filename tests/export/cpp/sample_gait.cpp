// Samples every track of a gaitforge spline file: the test compares these numbers with Python's.
//   sample_gait FILE TIMES_FILE  →  one line per track: name, then value, velocity and acceleration
//                                   at each time of TIMES_FILE (%.17g)
// A bad file prints the GaitError and exits 3.
#include "gaitforge_gait.hpp"

#include <cstdio>
#include <fstream>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: sample_gait FILE TIMES_FILE\n");
    return 2;
  }
  try {
    gaitforge::Gait gait = gaitforge::Gait::load(argv[1]);
    std::ifstream in(argv[2]);
    std::vector<double> times;
    for (double t; in >> t;) times.push_back(t);
    std::printf("robot %s joints %zu tracks %zu duration %.17g\n", gait.robot().c_str(), gait.joints().size(),
                gait.tracks().size(), gait.duration());
    for (const auto& track : gait.tracks()) {
      std::printf("%s", track.name.c_str());
      for (int nu = 0; nu <= 2; ++nu)
        for (double t : times) std::printf(" %.17g", track.value(t, nu));
      std::printf("\n");
    }
    std::vector<double> q = gait.joint_angles(times.empty() ? 0.0 : times.front());
    std::printf("joint_angles %zu\n", q.size());
  } catch (const gaitforge::GaitError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 3;
  }
  return 0;
}
