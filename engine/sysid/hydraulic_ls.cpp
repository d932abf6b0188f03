#include "engine/sysid/hydraulic_ls.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/signal/fft.hpp"
#include "engine/sysid/two_lanes.hpp"

namespace shakelab::sysid {

void IdentificationRecord::allocate(int n_blocks, std::size_t samples_per_block, double dt) {
  if (n_blocks < 1 || samples_per_block < 2 || !(dt > 0.0)) {
    std::ostringstream os;
    os << "IdentificationRecord::allocate: need blocks >= 1, block_len >= 2, dt > 0; got "
       << n_blocks << ", " << samples_per_block << ", " << dt;
    throw std::invalid_argument(os.str());
  }
  dt_s = dt;
  block_len = samples_per_block;
  blocks = n_blocks;
  const std::size_t n = samples_per_block * static_cast<std::size_t>(n_blocks);
  for (auto* v : {&u_v, &a_m_s2, &p1_pa, &p2_pa, &x_m, &spool_m, &load_cell_n}) v->assign(n, 0.0);
}

namespace {

// Zero-phase brick-wall low-pass of one block, in place, with its end-to-end line removed
// first (so the periodic extension the FFT implies has no jump) and added back.
void lowpass_block(double* s, std::size_t n, double dt, double fc, signal::RealFft& fft,
                   std::vector<std::complex<double>>& spec, std::vector<double>& buf) {
  const double y0 = s[0], slope = (s[n - 1] - s[0]) / static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) buf[i] = s[i] - y0 - slope * static_cast<double>(i);
  fft.forward(buf.data(), spec.data());
  const double df = 1.0 / (static_cast<double>(n) * dt);
  for (std::size_t k = 0; k < spec.size(); ++k) {
    if (static_cast<double>(k) * df > fc) spec[k] = 0.0;
  }
  fft.inverse(spec.data(), buf.data());
  for (std::size_t i = 0; i < n; ++i) s[i] = buf[i] + y0 + slope * static_cast<double>(i);
}

// Accumulates the (instrumental-variable) normal equations Z'Phi theta = Z'y of y = Phi theta,
// plus Phi'Phi and Phi'y for the residual. With Z = Phi it is ordinary least squares. Columns
// are scaled to unit norm before solving, which is what the condition number refers to.
template <int P>
struct Normal {
  using Vec = Eigen::Matrix<double, P, 1>;
  using Mat = Eigen::Matrix<double, P, P>;
  Mat zphi = Mat::Zero(), phiphi = Mat::Zero();
  Vec zy = Vec::Zero(), phiy = Vec::Zero();
  double yty = 0.0;
  void add(const Vec& phi, double y) { add(phi, phi, y); }
  void add(const Vec& z, const Vec& phi, double y) {
    zphi.noalias() += z * phi.transpose();
    phiphi.noalias() += phi * phi.transpose();
    zy.noalias() += z * y;
    phiy.noalias() += phi * y;
    yty += y * y;
  }
  struct Solution {
    Vec theta;
    double residual_rel;
    double condition;
  };
  Solution solve(const char* row) const {
    Vec sp, sz;
    for (int i = 0; i < P; ++i) {
      sp(i) = phiphi(i, i) > 0.0 ? 1.0 / std::sqrt(phiphi(i, i)) : 0.0;
      sz(i) = std::fabs(zphi(i, i)) > 0.0 ? 1.0 / std::sqrt(std::fabs(zphi(i, i))) : 0.0;
    }
    const Mat m = sz.asDiagonal() * zphi * sp.asDiagonal();
    Eigen::JacobiSVD<Mat> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto sv = svd.singularValues();
    if (!(sv(P - 1) > 1e-14 * sv(0))) {
      std::ostringstream os;
      os << "identify_hydraulics: regression of " << row << " is singular (singular values "
         << sv.transpose() << "): is the record excited?";
      throw std::invalid_argument(os.str());
    }
    const Vec ts = svd.solve(sz.asDiagonal() * zy);
    Solution out;
    out.theta = sp.asDiagonal() * ts;
    // ||y - Phi theta||^2 = y'y - 2 theta'Phi'y + theta'Phi'Phi theta.
    const double rss =
        std::max(0.0, yty - 2.0 * out.theta.dot(phiy) + out.theta.dot(phiphi * out.theta));
    out.residual_rel = yty > 0.0 ? std::sqrt(rss / yty) : 0.0;
    // Condition number of the column-scaled regressor matrix: sqrt of that of Phi'Phi.
    const Mat g = sp.asDiagonal() * phiphi * sp.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Mat> es(g);
    out.condition = std::sqrt(es.eigenvalues()(P - 1) / std::max(es.eigenvalues()(0), 1e-300));
    return out;
  }
};

// One block's signals and the work buffers of its velocity and filters: one lane of
// for_each_block_two_lanes (its own FFT plan and buffers, nothing shared with the other lane).
struct BlockSignals {
  explicit BlockSignals(std::size_t n)
      : x(n),
        v(n),
        dp(n),
        y(n),
        a(n),
        fp(n),
        u(n),
        yh(n),
        buf(n),
        fft(n),
        sx(fft.bins()),
        sa(fft.bins()),
        spec(fft.bins()) {}

  // Rod velocity of the block at the samples, from x (displacement) and a (acceleration).
  // Complementary in the frequency domain: j w X below the crossover, A/(j w) above, with
  // zero-phase weights W = 1/(1+(f/fc)^4) and 1-W. Displacement noise grows with f after
  // differentiation and accelerometer noise falls as 1/f after integration, so each is used
  // where it is small. The block's end-to-end displacement line gives the mean velocity.
  void velocity(double dt, double df, double crossover_hz) {
    const std::size_t n = x.size();
    const double x0 = x[0], slope = (x[n - 1] - x[0]) / static_cast<double>(n - 1);
    for (std::size_t i = 0; i < n; ++i) buf[i] = x[i] - x0 - slope * static_cast<double>(i);
    fft.forward(buf.data(), sx.data());
    fft.forward(a.data(), sa.data());
    spec[0] = 0.0;
    for (std::size_t k = 1; k < spec.size(); ++k) {
      const double f = static_cast<double>(k) * df;
      const std::complex<double> jw(0.0, 2.0 * std::numbers::pi * f);
      const double r = f / crossover_hz;
      const double w = 1.0 / (1.0 + r * r * r * r);
      spec[k] = w * jw * sx[k] + (1.0 - w) * sa[k] / jw;
    }
    if (n % 2 == 0) spec[n / 2] = spec[n / 2].real();
    fft.inverse(spec.data(), v.data());
    for (double& s : v) s += slope / dt;
  }

  std::vector<double> x, v, dp, y, a, fp, u, yh, buf;
  signal::RealFft fft;
  std::vector<std::complex<double>> sx, sa, spec;
};

}  // namespace

HydraulicEstimate identify_hydraulics(const IdentificationRecord& rec,
                                      const plant::PlantParams& known,
                                      const HydraulicLsOptions& opt) {
  const std::size_t n_all = rec.size();
  if (rec.block_len < 8 || rec.blocks < 1 || n_all != rec.block_len * rec.blocks ||
      !(rec.dt_s > 0.0)) {
    std::ostringstream os;
    os << "identify_hydraulics: inconsistent record (blocks " << rec.blocks << ", block_len "
       << rec.block_len << ", samples " << n_all << ", dt " << rec.dt_s << ")";
    throw std::invalid_argument(os.str());
  }
  if (opt.lowpass_hz < 0.0 || opt.velocity_crossover_hz <= 0.0 || opt.edge_s < 0.0) {
    std::ostringstream os;
    os << "identify_hydraulics: bad options (lowpass_hz " << opt.lowpass_hz
       << ", velocity_crossover_hz " << opt.velocity_crossover_hz << ", edge_s " << opt.edge_s
       << ")";
    throw std::invalid_argument(os.str());
  }
  const double dt = rec.dt_s;
  const std::size_t n = rec.block_len;
  const double v0 = known.hydraulic.chamber_volume_m3;
  const double half_ps =
      0.5 * (known.hydraulic.supply_pressure_pa - known.hydraulic.return_pressure_pa);
  const bool filter = opt.lowpass_hz > 0.0;
  const int iv_passes = filter ? std::max(0, opt.instrumental_passes) : 0;

  std::size_t edge = 0;
  if (filter) {
    edge = static_cast<std::size_t>(std::llround(opt.edge_s / dt));
    if (2 * edge + 8 > n) edge = 0;
  }
  const double df = 1.0 / (static_cast<double>(n) * dt);
  // Two lanes of block buffers (two_lanes.hpp): a block's copies, velocity and filters are
  // independent of the other blocks and run on two cores; the normal equations are summed on
  // this thread in block order, so the sums are the serial loop's, bit for bit.
  BlockSignals lanes[2] = {BlockSignals(n), BlockSignals(n)};

  Normal<3> row1;
  Normal<2> row2, row3;
  double tau_hat = 0.0, csp_hat = 0.0;
  std::vector<double> yhat_start(static_cast<std::size_t>(rec.blocks), 0.0);
  for (int pass = 0; pass <= iv_passes; ++pass) {
    const bool iv = pass > 0;
    // Row 1 (the rod) and its signals (a, Fp) do not involve the spool instrument, the one thing
    // an instrumental-variable pass changes: its sums are the first pass's, summed once.
    if (!iv) row1 = {};
    row2 = {};
    row3 = {};
    // Instrument for the spool: its noise-free response to the command under the previous
    // pass's (tau, C_sp), by the exact zero-order-hold recursion, carried across blocks: its
    // value at each block's start first (the one serial part), then each block from there.
    const double e = iv ? std::exp(-dt / tau_hat) : 0.0;
    if (iv) {
      double yhat = 0.0;
      for (int b = 0; b < rec.blocks; ++b) {
        yhat_start[static_cast<std::size_t>(b)] = yhat;
        const double* ub = rec.u_v.data() + static_cast<std::size_t>(b) * n;
        for (std::size_t i = 0; i < n; ++i) yhat = e * yhat + csp_hat * (1.0 - e) * ub[i];
      }
    }
    const auto prepare = [&](int b, int lane) {
      BlockSignals& w = lanes[lane];
      const std::size_t o = static_cast<std::size_t>(b) * n;
      double yhat = yhat_start[static_cast<std::size_t>(b)];
      for (std::size_t i = 0; i < n; ++i) {
        w.x[i] = rec.x_m[o + i];
        w.dp[i] = rec.p1_pa[o + i] - rec.p2_pa[o + i];
        w.y[i] = rec.spool_m[o + i];
        w.a[i] = rec.a_m_s2[o + i];
        w.fp[i] = rec.load_cell_n[o + i];
        w.u[i] = rec.u_v[o + i];
        w.yh[i] = yhat;
        if (iv) yhat = e * yhat + csp_hat * (1.0 - e) * w.u[i];
      }
      if (opt.velocity == VelocityEstimate::kComplementary) {
        w.velocity(dt, df, opt.velocity_crossover_hz);
      } else {
        for (std::size_t i = 0; i + 1 < n; ++i) w.v[i] = (w.x[i + 1] - w.x[i]) / dt;  // t_{i+1/2}
      }
      if (filter) {
        for (auto* sig : {&w.v, &w.dp, &w.y, &w.a, &w.fp, &w.u, &w.yh}) {
          if (sig == &w.yh && !iv) continue;
          if ((sig == &w.a || sig == &w.fp) && iv) continue;  // row 1's alone, summed in pass 0
          lowpass_block(sig->data(), n, dt, opt.lowpass_hz, w.fft, w.spec, w.buf);
        }
      }
    };
    const auto consume = [&](int /*b*/, int lane) {
      const BlockSignals& w = lanes[lane];
      const bool v_at_half = opt.velocity == VelocityEstimate::kDifference;
      for (std::size_t i = edge; i + 1 + edge < n; ++i) {
        const double vm = v_at_half ? w.v[i] : 0.5 * (w.v[i] + w.v[i + 1]);
        const double ddp = (w.dp[i + 1] - w.dp[i]) / dt;
        const double ym = 0.5 * (w.y[i] + w.y[i + 1]);
        const double yhm = 0.5 * (w.yh[i] + w.yh[i + 1]);
        const double dy = (w.y[i + 1] - w.y[i]) / dt;
        // u_i is what acted over the step [t_i, t_i+1], filtered or not. A command held over
        // each step is the sample sequence delayed by dt/2 (the hold's phase): band-limited, its
        // value at the step's middle t_i+1/2, where dy and ym sit, is the filtered u_i. The
        // midpoint (u_i + u_i+1)/2 is that value half a step later, which biased C_sp by +0.7 %
        // and tau by +1.4 % on the paper's noisy identification (+1.7 % and +2.2 % with the
        // shaped drive, whose spool content is higher) and so the FL force gain in 1-10 Hz.
        const double um = w.u[i];
        if (!iv) {
          const double am = 0.5 * (w.a[i] + w.a[i + 1]);
          const double dpm = 0.5 * (w.dp[i] + w.dp[i + 1]);
          const double fpm = 0.5 * (w.fp[i] + w.fp[i + 1]);
          row1.add(Eigen::Vector3d(vm, dpm, fpm), am);  // Eq 23 row 1
        }
        if (iv) {
          row2.add(Eigen::Vector2d(vm, yhm), Eigen::Vector2d(vm, ym), ddp);  // Eq 23 row 2
          row3.add(Eigen::Vector2d(yhm, um), Eigen::Vector2d(ym, um), dy);   // Eq 23 row 3
        } else {
          row2.add(Eigen::Vector2d(vm, ym), ddp);
          row3.add(Eigen::Vector2d(ym, um), dy);
        }
      }
    };
    for_each_block_two_lanes(rec.blocks, prepare, consume);
    const auto s3 = row3.solve("row 3 (spool)");
    tau_hat = -1.0 / s3.theta(0);
    csp_hat = s3.theta(1) * tau_hat;
    if (!(tau_hat > 0.0)) {
      std::ostringstream os;
      os << "identify_hydraulics: spool regression gives a non-positive time constant " << tau_hat
         << " s";
      throw std::invalid_argument(os.str());
    }
  }

  const auto s1 = row1.solve("row 1 (rod)");
  const auto s2 = row2.solve("row 2 (pressure)");
  const auto s3 = row3.solve("row 3 (spool)");

  HydraulicEstimate h;
  const double inv_mp = s1.theta(2);
  h.rod_mass_kg = 1.0 / inv_mp;
  h.area_m2 = s1.theta(1) / inv_mp;
  h.rod_damping_ns_m = -s1.theta(0) / inv_mp;
  h.bulk_modulus_pa = -s2.theta(0) * v0 / (2.0 * h.area_m2);
  h.flow_gain = s2.theta(1) * v0 / (2.0 * h.bulk_modulus_pa * std::sqrt(half_ps));
  h.spool_time_constant_s = tau_hat;
  h.spool_gain_m_v = csp_hat;
  h.fit_residual_rel = std::max({s1.residual_rel, s2.residual_rel, s3.residual_rel});
  h.condition_number = std::max({s1.condition, s2.condition, s3.condition});
  if (!filter && opt.auto_lowpass_hz > 0.0 && h.fit_residual_rel > opt.auto_residual_threshold) {
    HydraulicLsOptions again = opt;
    again.lowpass_hz = opt.auto_lowpass_hz;
    return identify_hydraulics(rec, known, again);
  }
  return h;
}

}  // namespace shakelab::sysid
