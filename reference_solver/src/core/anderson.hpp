// Anderson acceleration of the Gauss-Seidel sweep (type II, Walker & Ni 2011,
// "Anderson acceleration for fixed-point iterations", SIAM J. Numer. Anal. 49).
// One sweep is a map x -> G(x) on the impulses; Gauss-Seidel iterates it and converges
// linearly, slowly on a fragmented packing (about 0.998 per sweep: masses differ 121x
// between a parent and its a/11 fragments). Anderson keeps the last m differences
// dF_p = f_{p+1} - f_p, dG_p = G(x_{p+1}) - G(x_p) of the residuals f = G(x) - x and
// steps to
//     x+ = G(x) - dG gamma,   gamma = argmin |f - dF gamma|,
// the fixed point of the affine model through those iterates (GMRES on the sweep's
// linearisation once the contact regimes settle). Norm: sqrt(W_nn) |dr| per component
// (velocity units, so a light fragment's contact weighs what it moves). x+ is projected
// on each Coulomb cone and pushed into the bodies; the next sweep starts from it. A
// residual that more than doubles (the regimes changed) empties the memory. A step
// |dG gamma| longer than kMaxStep |f| is not taken (plain Gauss-Seidel for that sweep):
// on an infeasible problem (a jam) the residuals stop changing, dF -> 0 and gamma
// diverges; unguarded, the extrapolated impulses grow until r - gamma u^ rounds to r
// and the residual reads zero.
#pragma once
#include <vector>

#include "contact_kernel.hpp"
#include "contact_table.hpp"
#include "contact_view.hpp"
#include "parallel.hpp"
#include "world.hpp"

namespace dem2d {

// The impulses Anderson works on, behind two adapters: the stepper's contact table (a
// change is pushed into the bodies) and local-solve's plain vector r (u = W r + q).
struct TableImpulses {
  std::vector<Contact>& c;
  Body* b;
  ThreadTeam* team = nullptr;  // none: the sequential order's sweep is one thread
  std::size_t size() const { return c.size(); }
  template <class F>
  void each(F f) {
    for (std::size_t a = 0; a < size(); ++a) f(a);
  }
  double rn(std::size_t a) const { return c[a].rn; }
  double rt(std::size_t a) const { return c[a].rt; }
  double friction(std::size_t a) const { return c[a].mu; }
  void set(std::size_t a, double pn, double pt) {
    push_impulse(c[a], b, pn - c[a].rn, pt - c[a].rt);
    c[a].rn = pn;
    c[a].rt = pt;
  }
};
struct VectorImpulses {
  std::vector<double>& r;    // 2 per contact, [n, t]
  const std::vector<double>& mu;
  ThreadTeam* team = nullptr;
  std::size_t size() const { return mu.size(); }
  template <class F>
  void each(F f) {
    for (std::size_t a = 0; a < size(); ++a) f(a);
  }
  double rn(std::size_t a) const { return r[2 * a]; }
  double rt(std::size_t a) const { return r[2 * a + 1]; }
  double friction(std::size_t a) const { return mu[a]; }
  void set(std::size_t a, double pn, double pt) {
    r[2 * a] = pn;
    r[2 * a + 1] = pt;
  }
};

// The coloured solve's view (contact_view.hpp): slots, bodies in 32-byte records.
struct ViewImpulses {
  ContactView& v;
  ThreadTeam* team = nullptr;
  Isa isa = Isa::Scalar;  // not Scalar: both passes in AVX2 lanes (anderson_avx2.cpp)
  std::size_t size() const { return v.slots; }
  // f(a) for every slot, in slot order per body: colour after colour, the team splitting
  // each colour (its slots share no body, so every body sees its updates in the order of
  // one thread: bit-identical), then the overflow slots on this thread.
  template <class F>
  void each(F f) {
    const int T = team ? team->size() : 1;
    if (T > 1) {
      team->run([&](int k) {
        for (std::size_t c = 0; c < v.colours(); ++c) {
          const std::size_t b = v.colour_begin[c], n = v.colour_begin[c + 1] - b;
          for (std::size_t a = b + n * k / T; a < b + n * (k + 1) / T; ++a) f(a);
          team->barrier();
        }
      });
    } else {
      for (std::size_t a = 0; a < v.overflow_begin; ++a) f(a);
    }
    for (std::size_t a = v.overflow_begin; a < v.slots; ++a) f(a);
  }
  // As each, the colours' slots by lane blocks: fb(b0, b1) on blocks [b0, b1) of a colour
  // (all of them, in order, on one thread), then fs(a) on the overflow slots.
  template <class FB, class FS>
  void each_block(FB fb, FS fs) {
    const int T = team ? team->size() : 1;
    if (T > 1) {
      team->run([&](int k) {
        for (std::size_t c = 0; c < v.colours(); ++c) {
          const std::size_t b = v.colour_begin[c] / kLanes, n = v.colour_begin[c + 1] / kLanes - b;
          fb(b + n * k / T, b + n * (k + 1) / T);
          team->barrier();
        }
      });
    } else {
      fb(0, v.overflow_begin / kLanes);
    }
    for (std::size_t a = v.overflow_begin; a < v.slots; ++a) fs(a);
  }
  double rn(std::size_t a) const { return v.rn(a); }
  double rt(std::size_t a) const { return v.rt(a); }
  double friction(std::size_t a) const { return v.mu(a); }
  void set(std::size_t a, double pn, double pt) {
    const double dn = pn - v.rn(a), dt = pt - v.rt(a);
    const double nx = v.nx(a), ny = v.ny(a);
    const double px = dn * nx - dt * ny, py = dn * ny + dt * nx;
    const std::size_t i = v.bi(a), j = v.bj(a);
    if (j != v.bodies) {
      v.v[j].vx += v.bimx[j] * px;
      v.v[j].vy += v.bimy[j] * py;
      v.v[j].w -= v.biI[j] * v.rj(a) * dt;
    }
    if (i != v.bodies) {
      v.v[i].vx -= v.bimx[i] * px;
      v.v[i].vy -= v.bimy[i] * py;
      v.v[i].w -= v.biI[i] * v.ri(a) * dt;
    }
    v.rn(a) = pn;
    v.rt(a) = pt;
  }
};

// Anderson's columns (iterates, residuals, differences) hold a slot's two components
// kLanes entries apart, in blocks of kLanes slots [n0 n1 n2 n3 t0 t1 t2 t3]: the view's lane
// layout, so that the AVX2 passes load a block's components without shuffles.
inline std::size_t column_n(std::size_t a) { return 2 * (a - a % kLanes) + a % kLanes; }
inline std::size_t column_size(std::size_t slots) {
  return 2 * kLanes * ((slots + kLanes - 1) / kLanes);
}

// Pass 1's dot products over one block of slots (Anderson::kBlock).
struct AndersonSums {
  static constexpr int kMax = 16;  // Anderson::kMaxMemory
  double fn2 = 0, self = 0, gself = 0, rhs_new = 0;
  double dots[kMax] = {}, gdots[kMax] = {}, rhs[kMax] = {};
  void add(const AndersonSums& o, int n);
};

// Anderson's first pass on the view's slots [a0, a1) (multiples of 4), 4 at a time with
// AVX2 (anderson_avx2.cpp): the differences, and the sums added into S slot by slot in
// slot order, as the scalar pass does. P, Q: the no other columns of dF and dG.
void anderson_first_avx2(const ContactView& v, std::size_t a0, std::size_t a1,
                         const double* sw, const double* x, double* fprev, double* gprev,
                         double* Fh, double* Gh, bool prev, int no, const double* const* P,
                         const double* const* Q, AndersonSums& S);

// Anderson's second pass on the view's lane blocks [b0, b1) (anderson_avx2.cpp): with k
// columns dG[p] and weights gamma, the scalar pass's operations, 4 slots at a
// time; x (a column) receives the new iterate.
void anderson_lanes_avx2(ContactView& v, std::size_t b0, std::size_t b1, int k,
                         const double* const* dG, const double* gamma, double* x);

class Anderson {
 public:
  static constexpr int kMaxMemory = AndersonSums::kMax;
  static constexpr double kMaxStep = 1e3;
  // Steps every kPeriod sweeps (on the two-sweep map): half the cost for about the same
  // sweeps (pressure twin: 8.8 s against 12.1 s every sweep; plain Gauss-Seidel 31 s).
  static constexpr int kPeriod = 2;
  // Pass 1's sums are taken over blocks of kBlock slots and added in block order, so
  // they do not depend on the number of threads; up to kBlock slots (every scene of the
  // study) they are the one running sum of a single loop.
  static constexpr std::size_t kBlock = 4096;
  // m: memory (0 off). wn: W_nn per contact (the weights). x: the starting impulses.
  template <class Imp>
  void start(int m, const Imp& x, const double* wn);
  bool on() const { return m_ > 0; }
  // After a sweep: x holds G(x). Replaces the impulses by the accelerated iterate
  // (through x.set, which keeps the velocities consistent).
  template <class Imp>
  void step(Imp& x);

 private:
  int m_ = 0, count_ = 0, head_ = 0;
  bool have_prev_ = false;
  double fnorm_prev_ = 0;
  std::vector<double> sw_;           // sqrt(W_nn) per contact
  std::vector<double> x_;            // the iterate the sweep started from (column_n)
  std::vector<double> fprev_, gprev_;
  std::vector<double> dF_, dG_;      // m columns (column_size each)
  using Sums = AndersonSums;
  std::vector<Sums> blocks_;
  double gram_[kMaxMemory * kMaxMemory] = {};   // <dF_p, dF_q>
  double gramg_[kMaxMemory * kMaxMemory] = {};  // <dG_p, dG_q>, weighted by W_nn
};

}  // namespace dem2d
