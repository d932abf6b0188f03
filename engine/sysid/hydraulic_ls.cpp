#include "engine/sysid/hydraulic_ls.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/signal/fft.hpp"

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

  std::vector<double> x(n), v(n), dp(n), y(n), a(n), fp(n), u(n), yh(n), buf(n);
  signal::RealFft fft(n);
  std::vector<std::complex<double>> sx(fft.bins()), sa(fft.bins()), spec(fft.bins());
  std::size_t edge = 0;
  if (filter) {
    edge = static_cast<std::size_t>(std::llround(opt.edge_s / dt));
    if (2 * edge + 8 > n) edge = 0;
  }
  const double df = 1.0 / (static_cast<double>(n) * dt);

  // Rod velocity of one block at the samples (x holds the block's displacement, a its
  // acceleration). Complementary in the frequency domain: j w X below the crossover, A/(j w)
  // above, with zero-phase weights W = 1/(1+(f/fc)^4) and 1-W. Displacement noise grows with
  // f after differentiation and accelerometer noise falls as 1/f after integration, so each is
  // used where it is small. The block's end-to-end displacement line gives the mean velocity.
  auto velocity = [&]() {
    const double x0 = x[0], slope = (x[n - 1] - x[0]) / static_cast<double>(n - 1);
    for (std::size_t i = 0; i < n; ++i) buf[i] = x[i] - x0 - slope * static_cast<double>(i);
    fft.forward(buf.data(), sx.data());
    fft.forward(a.data(), sa.data());
    spec[0] = 0.0;
    for (std::size_t k = 1; k < spec.size(); ++k) {
      const double f = static_cast<double>(k) * df;
      const std::complex<double> jw(0.0, 2.0 * std::numbers::pi * f);
      const double r = f / opt.velocity_crossover_hz;
      const double w = 1.0 / (1.0 + r * r * r * r);
      spec[k] = w * jw * sx[k] + (1.0 - w) * sa[k] / jw;
    }
    if (n % 2 == 0) spec[n / 2] = spec[n / 2].real();
    fft.inverse(spec.data(), v.data());
    for (double& s : v) s += slope / dt;
  };

  Normal<3> row1;
  Normal<2> row2, row3;
  double tau_hat = 0.0, csp_hat = 0.0;
  for (int pass = 0; pass <= iv_passes; ++pass) {
    const bool iv = pass > 0;
    row1 = {};
    row2 = {};
    row3 = {};
    // Instrument for the spool: its noise-free response to the command under the previous
    // pass's (tau, C_sp), by the exact zero-order-hold recursion, carried across blocks.
    const double e = iv ? std::exp(-dt / tau_hat) : 0.0;
    double yhat = 0.0;
    for (int b = 0; b < rec.blocks; ++b) {
      const std::size_t o = static_cast<std::size_t>(b) * n;
      for (std::size_t i = 0; i < n; ++i) {
        x[i] = rec.x_m[o + i];
        dp[i] = rec.p1_pa[o + i] - rec.p2_pa[o + i];
        y[i] = rec.spool_m[o + i];
        a[i] = rec.a_m_s2[o + i];
        fp[i] = rec.load_cell_n[o + i];
        u[i] = rec.u_v[o + i];
        yh[i] = yhat;
        if (iv) yhat = e * yhat + csp_hat * (1.0 - e) * u[i];
      }
      if (opt.velocity == VelocityEstimate::kComplementary) {
        velocity();
      } else {
        for (std::size_t i = 0; i + 1 < n; ++i) v[i] = (x[i + 1] - x[i]) / dt;  // at t_{i+1/2}
      }
      if (filter) {
        for (auto* s : {&v, &dp, &y, &a, &fp, &u, &yh}) {
          if (s == &yh && !iv) continue;
          lowpass_block(s->data(), n, dt, opt.lowpass_hz, fft, spec, buf);
        }
      }
      const bool v_at_half = opt.velocity == VelocityEstimate::kDifference;
      for (std::size_t i = edge; i + 1 + edge < n; ++i) {
        const double vm = v_at_half ? v[i] : 0.5 * (v[i] + v[i + 1]);
        const double am = 0.5 * (a[i] + a[i + 1]);
        const double dpm = 0.5 * (dp[i] + dp[i + 1]);
        const double fpm = 0.5 * (fp[i] + fp[i + 1]);
        const double ddp = (dp[i + 1] - dp[i]) / dt;
        const double ym = 0.5 * (y[i] + y[i + 1]);
        const double yhm = 0.5 * (yh[i] + yh[i + 1]);
        const double dy = (y[i + 1] - y[i]) / dt;
        // u_i is what acted over the step [t_i, t_i+1], filtered or not. A command held over
        // each step is the sample sequence delayed by dt/2 (the hold's phase): band-limited, its
        // value at the step's middle t_i+1/2, where dy and ym sit, is the filtered u_i. The
        // midpoint (u_i + u_i+1)/2 is that value half a step later, which biased C_sp by +0.7 %
        // and tau by +1.4 % on the paper's noisy identification (+1.7 % and +2.2 % with the
        // shaped drive, whose spool content is higher) and so the FL force gain in 1-10 Hz.
        const double um = u[i];
        row1.add(Eigen::Vector3d(vm, dpm, fpm), am);  // Eq 23 row 1
        if (iv) {
          row2.add(Eigen::Vector2d(vm, yhm), Eigen::Vector2d(vm, ym), ddp);  // Eq 23 row 2
          row3.add(Eigen::Vector2d(yhm, um), Eigen::Vector2d(ym, um), dy);   // Eq 23 row 3
        } else {
          row2.add(Eigen::Vector2d(vm, ym), ddp);
          row3.add(Eigen::Vector2d(ym, um), dy);
        }
      }
    }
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
