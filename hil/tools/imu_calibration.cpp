#include "imu_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "dxl_tool.hpp"

namespace dxl_tool::imu {

const char* const kChannelNames[kChannels] = {"GYRO_X", "GYRO_Y", "GYRO_Z", "ACCEL_X", "ACCEL_Y", "ACCEL_Z"};

namespace {

constexpr double kCenter = 512.0;      // nominal zero of every channel
constexpr double kNominalPerG = 128.0; // LIS331DLH at +-4 g (dynamixel-cm730-mx28.md §3.2)
constexpr int kMaxCount = 1023;
constexpr std::size_t kActivitySamples = 5;  // the gyro activity is a mean over this many samples

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

[[noreturn]] void fail(const std::string& step, const std::string& what) { throw Failure{kCalibration, step + ": " + what}; }

// The poses, in the order fit_accel takes them, with the accelerometer axis along gravity and its sign.
struct PoseSpec {
  const char* name;
  int axis;  // 0 ACCEL_X, 1 ACCEL_Y, 2 ACCEL_Z
  int sign;  // +1 / -1; 0 = either (upright: ACCEL_Z's sign is what we measure)
  const char* description;
};
constexpr PoseSpec kPoses[6] = {
    {"upright", 2, 0, "upright"},
    {"upside_down", 2, 0, "upside down"},  // the opposite of upright's sign
    {"on_back", 1, +1, "on its back"},
    {"on_front", 1, -1, "on its front"},
    {"on_left_side", 0, +1, "on its left side"},
    {"on_right_side", 0, -1, "on its right side"},
};

class Runner {
 public:
  Runner(SampleSource& source, const Settings& s, const Ui& ui) : src_(source), s_(s), ui_(ui) {}

  Result run() {
    const auto info = steps(s_);
    Result r;
    r.angle_deg = s_.angle_deg;
    std::array<std::array<double, 3>, 6> pose_means{};
    int upright_sign = 0;
    for (std::size_t k = 0; k < info.size(); ++k) {
      step_ = std::string("step ") + std::to_string(k + 1) + "/" + std::to_string(info.size()) + " (" + info[k].name + ")";
      const std::string name = info[k].name;
      if (name == "turn_ccw" || name == "turn_cw") {
        Turn t = turn(info[k].instruction, name == "turn_ccw" ? +1 : -1);
        (name == "turn_ccw" ? r.ccw : r.cw) = t;
        r.poses.emplace_back(name, t.after);
        continue;
      }
      const Window w = still_pose(info[k].instruction);
      int p = 0;
      while (name != kPoses[p].name) ++p;
      int sign = kPoses[p].sign;
      if (p == 1) sign = -upright_sign;
      check_pose(w, kPoses[p], sign);
      if (p == 0) {
        upright_sign = w.mean[kAz] >= kCenter ? +1 : -1;
        std::array<double, 3> z{w.mean[kGx], w.mean[kGy], w.mean[kGz]};
        for (int i = 0; i < 3; ++i)
          if (std::abs(z[i] - kCenter) > 64)
            fail(step_, std::string(kChannelNames[i]) + " reads " + fmt("%.1f", z[i]) +
                            " at rest, more than 64 counts from 512: the robot was turning, or the gyro is faulty");
        zero_ = z;
        // Quiet: the activity of still samples stays below this (half a count, plus four times the
        // noise of a kActivitySamples mean).
        const double sd = std::max({w.sd[kGx], w.sd[kGy], w.sd[kGz]});
        quiet_ = 0.5 + 4.0 * sd / std::sqrt(static_cast<double>(kActivitySamples));
      }
      for (int i = 0; i < 3; ++i) pose_means[p][i] = w.mean[kAx + i];
      r.poses.emplace_back(name, w);
      say(step_ + ": still " + fmt("%.2f", w.t1 - w.t0) + " s, " + means_text(w));
    }
    // Gyro scale: the two opposite turns together cancel an error of the zero (to the extent the
    // two integration intervals are equally long); each alone is reported for comparison.
    const double A = s_.angle_deg;
    const double iz_ccw = r.ccw.integral[2], iz_cw = r.cw.integral[2];
    r.ccw_dps_per_count = A / iz_ccw;
    r.cw_dps_per_count = A / -iz_cw;
    r.gyro_dps_per_count = 2.0 * A / (iz_ccw - iz_cw);
    const double disagree = std::abs(r.ccw_dps_per_count - r.cw_dps_per_count) / r.gyro_dps_per_count;
    if (disagree > 0.10)
      throw Failure{kCalibration, "the two turns disagree: counter-clockwise " + fmt("%.4f", r.ccw_dps_per_count) +
                                      ", clockwise " + fmt("%.4f", r.cw_dps_per_count) + " dps/count (" +
                                      fmt("%.0f", 100 * disagree) + " % apart): one of them was not " + fmt("%g", A) + " deg"};
    // Accelerometer.
    const AccelFit fit = fit_accel(pose_means);
    for (int i = 0; i < 3; ++i) {
      const double k = std::abs(fit.counts_per_g[i]);
      if (!(k > 0.5 * kNominalPerG && k < 2.0 * kNominalPerG) || std::abs(fit.zero[i] - kCenter) > 64)
        throw Failure{kCalibration, std::string(kChannelNames[kAx + i]) + ": zero " + fmt("%.1f", fit.zero[i]) + ", " +
                                        fmt("%.1f", k) + " counts per g from the poses along it (expected about 512 and 128): "
                                        "were the poses the ones asked for?"};
      r.accel_zero[i] = fit.zero[i];
      r.accel_counts_per_g[i] = k;
    }
    r.accel_z_sign = fit.counts_per_g[2] < 0 ? -1 : +1;
    // Gyro zero and noise over every still window.
    for (int i = 0; i < 3; ++i) {
      double m = 0, v = 0;
      for (const auto& [n, w] : r.poses) {
        m += w.mean[i];
        v += w.sd[i] * w.sd[i];
      }
      r.gyro_zero[i] = m / static_cast<double>(r.poses.size());
      r.gyro_zero_sd[i] = std::sqrt(v / static_cast<double>(r.poses.size()));
    }
    r.samples = samples_.size();
    if (samples_.size() > 1)
      r.sample_period_s = (samples_.back().t - samples_.front().t) / static_cast<double>(samples_.size() - 1);
    return r;
  }

 private:
  void say(const std::string& line) const {
    if (ui_.say) ui_.say(line);
  }

  std::string means_text(const Window& w) const {
    std::string t;
    for (int i = 0; i < kChannels; ++i) t += std::string(i ? " " : "") + kChannelNames[i] + " " + fmt("%.1f", w.mean[i]);
    return t;
  }

  std::size_t take() {
    if (g_stop) throw Failure{kInterrupted, "interrupted"};
    samples_.push_back(src_.next());
    return samples_.size() - 1;
  }

  void prompt(const std::string& instruction) {
    if (!s_.guided) {
      say(step_ + ": " + instruction);
      return;
    }
    if (!ui_.ask || !ui_.ask(step_ + ": " + instruction)) throw Failure{kUsage, step_ + ": the input ended before Enter (no terminal? use --scripted)"};
  }

  // Index of the first sample at or after time t.
  std::size_t first_at(double t) const {
    auto it = std::lower_bound(samples_.begin(), samples_.end(), t - 1e-9, [](const Sample& s, double x) { return s.t < x; });
    return static_cast<std::size_t>(it - samples_.begin());
  }

  // Waits until the last `need_s` seconds (of samples taken from now on) are still; returns the last
  // still_s of them.
  Window wait_still(double need_s, const std::string& what) {
    const std::size_t from = samples_.size();
    std::string why = "no samples";
    const std::array<double, 3>* zero = zero_ ? &*zero_ : nullptr;
    while (true) {
      const std::size_t k = take();
      const double now = samples_[k].t;
      if (now - samples_[from].t > s_.timeout_s)
        fail(step_, "the robot was not held still for " + fmt("%.1f", need_s) + " s within " + fmt("%.0f", s_.timeout_s) +
                        " s " + what + " (" + why + ")");
      if (now - samples_[from].t < need_s - 1e-9) continue;
      const std::size_t f = std::max(from, first_at(now - need_s));
      why = not_still_reason(window_stats(samples_, f, k), s_, zero);
      if (!why.empty()) continue;
      return window_stats(samples_, std::max(f, first_at(now - s_.still_s)), k);
    }
  }

  // Waits until a channel leaves the still window `ref`; returns that sample's index.
  std::size_t wait_motion(const Window& ref, const std::string& what) {
    const std::size_t from = samples_.size();
    while (true) {
      const std::size_t k = take();
      const Sample& x = samples_[k];
      if (x.t - samples_[from].t > s_.timeout_s) fail(step_, "no motion within " + fmt("%.0f", s_.timeout_s) + " s: " + what);
      for (int i = 0; i < kChannels; ++i) {
        const double ref_value = i < 3 && zero_ ? (*zero_)[i] : ref.mean[i];
        const double limit = i < 3 ? s_.motion_gyro : s_.motion_accel;
        if (std::abs(x.c[i] - ref_value) > limit) return k;
      }
    }
  }

  // How far the gyro is from `zero` (a still window's gyro means) at sample k: the largest over the
  // three channels of |mean of (count - zero) over the kActivitySamples samples up to k| (counts).
  double activity(std::size_t k, const Window& zero) const {
    const std::size_t first = k + 1 >= kActivitySamples ? k + 1 - kActivitySamples : 0;
    double most = 0;
    for (int i = 0; i < 3; ++i) {
      double sum = 0;
      for (std::size_t j = first; j <= k; ++j) sum += samples_[j].c[i] - zero.mean[i];
      most = std::max(most, std::abs(sum) / static_cast<double>(k - first + 1));
    }
    return most;
  }

  Window still_pose(const std::string& instruction) {
    prompt(instruction);
    if (!s_.guided && last_) wait_motion(*last_, instruction);
    // still_s + guard_s, and the last still_s of it: the end of the motion settling is left out.
    const Window w = wait_still(s_.still_s + s_.guard_s, s_.guided ? "after Enter" : "after it moved");
    last_ = w;
    return w;
  }

  void check_pose(const Window& w, const PoseSpec& p, int sign) const {
    std::array<double, 3> d{};
    int dominant = 0;
    for (int i = 0; i < 3; ++i) {
      d[i] = w.mean[kAx + i] - kCenter;
      if (std::abs(d[i]) > std::abs(d[dominant])) dominant = i;
    }
    const std::string want = std::string(kChannelNames[kAx + p.axis]);
    if (dominant != p.axis || std::abs(d[p.axis]) < 0.5 * kNominalPerG)
      fail(step_, std::string("the robot is not ") + p.description + ": " + kChannelNames[kAx + dominant] + " (" +
                      fmt("%.0f", w.mean[kAx + dominant]) + "), not " + want + " (" + fmt("%.0f", w.mean[kAx + p.axis]) +
                      "), is the axis along gravity");
    if (std::abs(d[p.axis]) > 2.0 * kNominalPerG)
      fail(step_, want + " reads " + fmt("%.0f", w.mean[kAx + p.axis]) + ", more than 2 g from 512: not an accelerometer at rest");
    if (sign != 0 && (d[p.axis] > 0 ? 1 : -1) != sign)
      fail(step_, std::string("the robot is not ") + p.description + ": " + want + " reads " + fmt("%.0f", w.mean[kAx + p.axis]) +
                      (sign > 0 ? ", expected above 512 (+1 g)" : ", expected below 512 (-1 g)") +
                      (p.axis == 2 ? " (the opposite of upright)" : ""));
  }

  Turn turn(const std::string& instruction, int direction) {
    const std::string dir = direction > 0 ? "counter-clockwise" : "clockwise";
    if (s_.guided) {
      prompt(instruction);
      last_ = wait_still(s_.still_s + s_.guard_s, "before the turn");
      say("Turn now (" + dir + ").");
    } else {
      say(step_ + ": " + instruction);
    }
    if (!last_) fail(step_, "no still window before the turn");
    const std::size_t m = wait_motion(*last_, instruction);
    // The motion was seen when it was already well under way: walk back to where the gyro first left
    // its zero, so that the zero before the turn comes from still samples only (a slowly starting
    // turn would otherwise leak into it, and at 3.125 dps/count half a count of zero error is 2 %).
    // (The zero here and below is the nearest still window's, not step 1's: a slow drift of the
    // gyro's zero over the run does not count as motion.)
    const Window reference = *last_;
    std::size_t k = m;
    while (k > 0 && activity(k - 1, reference) > quiet_) --k;
    const double onset = samples_[k >= kActivitySamples ? k - kActivitySamples : 0].t;
    // The zero before the turn: the still_s that end guard_s before the onset.
    const std::size_t pre_last = std::max<std::size_t>(first_at(onset - s_.guard_s), 1) - 1;
    const std::size_t pre_first = first_at(samples_[pre_last].t - s_.still_s);
    const Window before = window_stats(samples_, pre_first, pre_last);
    const std::array<double, 3>* zero = zero_ ? &*zero_ : nullptr;
    if (const std::string why = not_still_reason(before, s_, zero); !why.empty() || before.t1 - before.t0 < 0.9 * s_.still_s)
      fail(step_, "the robot was not held still for " + fmt("%.1f", s_.still_s + s_.guard_s) + " s before the turn (" +
                      (why.empty() ? "too short" : why) + ")");
    wait_still(s_.still_s + s_.guard_s, "after the turn");
    // The same at the end: the zero after the turn starts guard_s after the gyro last left its zero.
    Window after;
    while (true) {
      std::size_t e = samples_.size() - 1;
      while (e > m && activity(e, before) <= quiet_) --e;
      const double now = samples_.back().t;
      if (now - samples_[e].t >= s_.guard_s + s_.still_s - 1e-9) {
        after = window_stats(samples_, first_at(now - s_.still_s), samples_.size() - 1);
        if (not_still_reason(after, s_, zero).empty()) break;
      }
      if (now - samples_[m].t > s_.timeout_s)
        fail(step_, "the robot was not held still for " + fmt("%.1f", s_.still_s + s_.guard_s) + " s within " +
                        fmt("%.0f", s_.timeout_s) + " s after the turn (the gyro kept leaving its zero)");
      take();
    }
    last_ = after;
    Turn t = integrate_turn(samples_, before, after);
    const double iz = t.integral[2];
    if (t.saturated_samples > 0)
      fail(step_, "the gyro saturated (a channel read 0 or 1023 in " + std::to_string(t.saturated_samples) +
                      " samples): turn more slowly, the rate was beyond the sensor's range");
    const double off = std::max(std::abs(t.integral[0]), std::abs(t.integral[1]));
    if (std::abs(iz) < 3.0 * off && off >= 10.0)
      fail(step_, "the turn was not about the vertical axis: GYRO_X " + fmt("%.1f", t.integral[0]) + ", GYRO_Y " +
                      fmt("%.1f", t.integral[1]) + ", GYRO_Z " + fmt("%.1f", iz) + " counts*s");
    if (t.peak < 20.0 || std::abs(iz) < 50.0)
      fail(step_, "turn too small: GYRO_Z integrated " + fmt("%.1f", iz) + " counts*s, peak " + fmt("%.0f", t.peak) +
                      " counts from its zero (need at least 50 counts*s and 20 counts): turn by a larger angle "
                      "(--angle-deg, or several turns)");
    if ((iz > 0 ? 1 : -1) != direction)
      fail(step_, "GYRO_Z integrated " + fmt("%.1f", iz) + " counts*s, the sign of a " +
                      (direction > 0 ? "clockwise" : "counter-clockwise") + " turn: was it turned " + dir + "?");
    say(step_ + ": GYRO_Z " + fmt("%+.2f", iz) + " counts*s over " + fmt("%.2f", t.t1 - t.t0) + " s (peak " +
        fmt("%.0f", t.peak) + " counts): " + fmt("%.4f", s_.angle_deg / std::abs(iz)) + " dps/count");
    return t;
  }

  SampleSource& src_;
  const Settings& s_;
  const Ui& ui_;
  std::vector<Sample> samples_;
  std::optional<Window> last_;
  std::optional<std::array<double, 3>> zero_;
  double quiet_ = 1.0;
  std::string step_;
};

std::string vec_text(const std::array<double, 3>& v, const char* f) {
  std::string t(1, '[');  // (not "[" + ...: GCC 12 warns falsely about it, -Wrestrict)
  for (int i = 0; i < 3; ++i) t.append(i ? ", " : "").append(fmt(f, v[i]));
  return t.append("]");
}

}  // namespace

Window window_stats(const std::vector<Sample>& samples, std::size_t first, std::size_t last) {
  Window w;
  w.first = first;
  w.last = last;
  if (samples.empty() || last < first || last >= samples.size()) return w;
  w.t0 = samples[first].t;
  w.t1 = samples[last].t;
  const double n = static_cast<double>(last - first + 1);
  for (int i = 0; i < kChannels; ++i) {
    double sum = 0, sq = 0;
    int lo = samples[first].c[i], hi = lo;
    for (std::size_t k = first; k <= last; ++k) {
      const int v = samples[k].c[i];
      sum += v;
      sq += static_cast<double>(v) * v;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    w.mean[i] = sum / n;
    w.sd[i] = std::sqrt(std::max(0.0, sq / n - w.mean[i] * w.mean[i]));
    w.min[i] = lo;
    w.max[i] = hi;
  }
  return w;
}

std::string not_still_reason(const Window& w, const Settings& s, const std::array<double, 3>* zero) {
  for (int i = 0; i < 3; ++i) {
    if (w.sd[i] > s.gyro_sd_max)
      return std::string(kChannelNames[i]) + " varied by " + fmt("%.1f", w.sd[i]) + " counts (sd; still is below " +
             fmt("%.1f", s.gyro_sd_max) + ")";
    if (zero && std::abs(w.mean[i] - (*zero)[i]) > s.gyro_zero_tol)
      return std::string(kChannelNames[i]) + " read " + fmt("%.1f", w.mean[i] - (*zero)[i]) + " counts from its zero (turning)";
  }
  for (int i = kAx; i < kChannels; ++i)
    if (w.max[i] - w.min[i] > s.accel_range_max)
      return std::string(kChannelNames[i]) + " moved over " + std::to_string(w.max[i] - w.min[i]) + " counts (still is within " +
             fmt("%.0f", s.accel_range_max) + ")";
  return {};
}

Turn integrate_turn(const std::vector<Sample>& samples, const Window& before, const Window& after) {
  Turn t;
  t.before = before;
  t.after = after;
  const std::size_t a = before.last, b = after.first;  // the integration runs from the end of one window to the start of the other
  if (b <= a || b >= samples.size()) return t;
  t.t0 = samples[a].t;
  t.t1 = samples[b].t;
  const double span = after.mid() - before.mid();
  auto zero = [&](int i, double time) {
    const double u = span > 0 ? (time - before.mid()) / span : 0.0;
    return before.mean[i] + u * (after.mean[i] - before.mean[i]);
  };
  for (std::size_t k = a + 1; k <= b; ++k) {
    const Sample& p = samples[k - 1];
    const Sample& q = samples[k];
    const double dt = q.t - p.t;
    for (int i = 0; i < 3; ++i) t.integral[i] += 0.5 * dt * ((p.c[i] - zero(i, p.t)) + (q.c[i] - zero(i, q.t)));
    t.peak = std::max(t.peak, std::abs(q.c[kGz] - zero(kGz, q.t)));
    for (int i = 0; i < 3; ++i)
      if (q.c[i] <= 0 || q.c[i] >= kMaxCount) {
        ++t.saturated_samples;
        break;
      }
  }
  return t;
}

AccelFit fit_accel(const std::array<std::array<double, 3>, 6>& m) {
  // Pose pairs along each axis: (+g pose, -g pose). Z: upright and upside down (+g upright when the
  // sign is +1; a negative scale says otherwise).
  constexpr int plus[3] = {4, 2, 0}, minus[3] = {5, 3, 1};
  AccelFit f;
  for (int i = 0; i < 3; ++i) {
    f.zero[i] = 0.5 * (m[plus[i]][i] + m[minus[i]][i]);
    f.counts_per_g[i] = 0.5 * (m[plus[i]][i] - m[minus[i]][i]);
  }
  // Gravity's share along the pose's axis, from the other two axes' readings: sqrt(1 - u_j^2 - u_k^2).
  for (int round = 0; round < 5; ++round) {
    AccelFit next = f;
    for (int i = 0; i < 3; ++i) {
      double u[2];
      for (int side = 0; side < 2; ++side) {
        const auto& a = m[side == 0 ? plus[i] : minus[i]];
        double off = 0;
        for (int j = 0; j < 3; ++j)
          if (j != i && f.counts_per_g[j] != 0) off += std::pow((a[j] - f.zero[j]) / f.counts_per_g[j], 2);
        u[side] = std::sqrt(std::max(0.0, 1.0 - off));
      }
      const double ap = m[plus[i]][i], am = m[minus[i]][i];
      if (u[0] + u[1] < 1e-6) continue;
      next.counts_per_g[i] = (ap - am) / (u[0] + u[1]);
      next.zero[i] = ap - next.counts_per_g[i] * u[0];
    }
    f = next;
  }
  return f;
}

std::vector<StepInfo> steps(const Settings& s) {
  const std::string a = fmt("%g", s.angle_deg);
  const bool g = s.guided;
  const std::string enter = g ? ", then press Enter" : "";
  return {
      {"upright", "hold the robot still, upright (as if standing, feet down), clear of the table" + enter},
      {"turn_ccw", g ? "hold it upright and still and press Enter; when told, turn it " + a +
                           " deg counter-clockwise (seen from above) about the vertical axis, evenly over about 5 s, then hold it still"
                     : "turn it " + a + " deg counter-clockwise (seen from above) about the vertical axis, then hold it still"},
      {"turn_cw", g ? "press Enter; when told, turn it back " + a + " deg clockwise, the same way, then hold it still"
                    : "turn it back " + a + " deg clockwise, then hold it still"},
      {"upside_down", "hold it still, upside down (head down)" + enter},
      {"on_back", "lay it on its back (face up), still" + enter},
      {"on_front", "lay it on its front (face down), still" + enter},
      {"on_left_side", "lay it on its left side, still" + enter},
      {"on_right_side", "lay it on its right side, still" + enter},
  };
}

Result calibrate(SampleSource& source, const Settings& settings, const Ui& ui) { return Runner(source, settings, ui).run(); }

std::string result_yaml(const Result& r, const std::string& header) {
  std::ostringstream y;
  y << "# " << header << "\n";
  y << "# For darwin-walk --config (keys of assets/controller/default.yaml):\n";
  y << "imu:\n";
  y << "  gyro_dps_per_count: " << fmt("%.4f", r.gyro_dps_per_count) << "   # 2 x " << fmt("%g", r.angle_deg)
    << " deg over GYRO_Z " << fmt("%+.1f", r.ccw.integral[2]) << " / " << fmt("%+.1f", r.cw.integral[2])
    << " counts*s (each turn alone: " << fmt("%.4f", r.ccw_dps_per_count) << ", " << fmt("%.4f", r.cw_dps_per_count) << ")\n";
  y << "  accel_z_sign: " << r.accel_z_sign << "   # ACCEL_Z " << fmt("%.1f", r.poses.front().second.mean[kAz])
    << " upright\n";
  y << "  gyro_zero_counts: " << vec_text(r.gyro_zero, "%.2f") << "   # GYRO_X, GYRO_Y, GYRO_Z at rest (noise sd "
    << vec_text(r.gyro_zero_sd, "%.2f") << ")\n";
  y << "  accel_zero_counts: " << vec_text(r.accel_zero, "%.2f") << "   # ACCEL_X, ACCEL_Y, ACCEL_Z at 0 g\n";
  y << "  accel_counts_per_g: " << vec_text(r.accel_counts_per_g, "%.2f") << "\n";
  return y.str();
}

std::string result_json(const Result& r, const std::string& out) {
  auto arr = [](const std::array<double, 3>& v) { return vec_text(v, "%.4f"); };
  auto turn = [](const Turn& t) {
    return "{\"gyro_z_counts_s\":" + fmt("%.4f", t.integral[2]) + ",\"gyro_x_counts_s\":" + fmt("%.4f", t.integral[0]) +
           ",\"gyro_y_counts_s\":" + fmt("%.4f", t.integral[1]) + ",\"duration_s\":" + fmt("%.4f", t.t1 - t.t0) +
           ",\"peak_counts\":" + fmt("%.1f", t.peak) + "}";
  };
  std::string j = "{\"angle_deg\":" + fmt("%.6g", r.angle_deg) + ",\"gyro_dps_per_count\":" + fmt("%.6g", r.gyro_dps_per_count) +
                  ",\"ccw_dps_per_count\":" + fmt("%.6g", r.ccw_dps_per_count) + ",\"cw_dps_per_count\":" +
                  fmt("%.6g", r.cw_dps_per_count) + ",\"accel_z_sign\":" + std::to_string(r.accel_z_sign) +
                  ",\"gyro_zero_counts\":" + arr(r.gyro_zero) + ",\"gyro_zero_sd_counts\":" + arr(r.gyro_zero_sd) +
                  ",\"accel_zero_counts\":" + arr(r.accel_zero) + ",\"accel_counts_per_g\":" + arr(r.accel_counts_per_g) +
                  ",\"turn_ccw\":" + turn(r.ccw) + ",\"turn_cw\":" + turn(r.cw) + ",\"samples\":" + std::to_string(r.samples) +
                  ",\"sample_period_ms\":" + fmt("%.3f", 1000 * r.sample_period_s) + ",\"out\":\"";
  for (char c : out) j += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return j + "\"}";
}

std::string result_text(const Result& r) {
  std::ostringstream t;
  t << "gyro: " << fmt("%.4f", r.gyro_dps_per_count) << " dps/count (counter-clockwise turn alone "
    << fmt("%.4f", r.ccw_dps_per_count) << ", clockwise " << fmt("%.4f", r.cw_dps_per_count) << "); zero "
    << vec_text(r.gyro_zero, "%.2f") << " counts, noise sd " << vec_text(r.gyro_zero_sd, "%.2f") << "\n";
  t << "accelerometer: zero " << vec_text(r.accel_zero, "%.2f") << " counts, " << vec_text(r.accel_counts_per_g, "%.2f")
    << " counts per g, ACCEL_Z sign " << std::showpos << r.accel_z_sign << std::noshowpos << "\n";
  double lo = 1e9;
  for (double s : r.gyro_zero_sd) lo = std::min(lo, s);
  if (lo < 0.3)
    t << "note: a gyro channel reads almost constant at rest (noise sd " << fmt("%.2f", lo)
      << " counts): its zero is known only to about +-0.5 count, which the two opposite turns cancel\n";
  return t.str();
}

}  // namespace dxl_tool::imu
