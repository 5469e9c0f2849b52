// Pinocchio C++ rnea, crba and aba per call, for scripts/bench-peers.sh (armlab's own code).
// Usage: pin_dyn_bench MODEL.txt STATES.txt [reps]
//   MODEL.txt:  Pinocchio's URDF-parser output saved as a text archive (Model::saveToText),
//               gravity [0 0 -9.81];
//   STATES.txt: one state per line, nq values of q (Pinocchio's layout), then nv of v, nv of a,
//               nv of tau.
// Prints one line per algorithm: `<name>_ns runs=[...] median=<ns per call>`, each call taking
// the next state (cycling), timed over 200,000 calls per run.
#include <pinocchio/serialization.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using clk = std::chrono::steady_clock;
static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
static std::string fmt(const std::vector<double>& v) {
  std::ostringstream s; s << "[";
  for (size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << "]"; return s.str();
}

int main(int argc, char** argv) {
  if (argc < 3) { std::fprintf(stderr, "usage: pin_dyn_bench MODEL.txt STATES.txt [reps]\n"); return 2; }
  const int reps = argc > 3 ? std::atoi(argv[3]) : 3;
  pinocchio::Model model;
  model.loadFromText(argv[1]);
  pinocchio::Data data(model);
  std::vector<Eigen::VectorXd> Q, V, A, T;
  {
    std::ifstream in(argv[2]);
    std::string line;
    while (std::getline(in, line)) {
      std::istringstream ss(line);
      Eigen::VectorXd q(model.nq), v(model.nv), a(model.nv), t(model.nv);
      for (int i = 0; i < model.nq; ++i) ss >> q[i];
      for (int i = 0; i < model.nv; ++i) ss >> v[i];
      for (int i = 0; i < model.nv; ++i) ss >> a[i];
      for (int i = 0; i < model.nv; ++i) ss >> t[i];
      if (!ss) break;
      Q.push_back(q); V.push_back(v); A.push_back(a); T.push_back(t);
    }
  }
  const size_t N = Q.size();
  if (N == 0) { std::fprintf(stderr, "no states in %s\n", argv[2]); return 1; }
  std::printf("pinocchio %s, nq=%d, nv=%d, states=%zu\n", PINOCCHIO_VERSION, model.nq, model.nv, N);
  const size_t CALLS = 200000;
  std::vector<double> rn, cr, ab;
  double sink = 0;
  for (int r = 0; r < reps; ++r) {
    auto t0 = clk::now();
    for (size_t i = 0; i < CALLS; ++i) {
      const size_t k = i % N;
      sink += pinocchio::rnea(model, data, Q[k], V[k], A[k])[0];
    }
    rn.push_back(std::chrono::duration<double, std::nano>(clk::now() - t0).count() / CALLS);
    t0 = clk::now();
    for (size_t i = 0; i < CALLS; ++i) {
      sink += pinocchio::crba(model, data, Q[i % N])(0, 0);
    }
    cr.push_back(std::chrono::duration<double, std::nano>(clk::now() - t0).count() / CALLS);
    t0 = clk::now();
    for (size_t i = 0; i < CALLS; ++i) {
      const size_t k = i % N;
      sink += pinocchio::aba(model, data, Q[k], V[k], T[k])[0];
    }
    ab.push_back(std::chrono::duration<double, std::nano>(clk::now() - t0).count() / CALLS);
  }
  std::printf("rnea_ns runs=%s median=%.1f\n", fmt(rn).c_str(), median(rn));
  std::printf("crba_ns runs=%s median=%.1f\n", fmt(cr).c_str(), median(cr));
  std::printf("aba_ns runs=%s median=%.1f\n", fmt(ab).c_str(), median(ab));
  std::printf("(sink %g)\n", sink);
  return 0;
}
