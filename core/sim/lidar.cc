#include "core/sim/lidar.h"

#include <algorithm>
#include <cmath>

#include "core/common/angles.h"

namespace vantage {

Status LidarOptions::Validate() const {
  if (horizontal_beams < 1) return Status::InvalidArgument("horizontal_beams must be >= 1");
  if (vertical_beams < 1) return Status::InvalidArgument("vertical_beams must be >= 1");
  if (!std::isfinite(min_elevation_rad) || min_elevation_rad < -kPi / 2) {
    return Status::InvalidArgument("min_elevation_rad must be finite and >= -pi/2");
  }
  if (!std::isfinite(max_elevation_rad) || max_elevation_rad > kPi / 2 ||
      max_elevation_rad < min_elevation_rad) {
    return Status::InvalidArgument(
        "max_elevation_rad must be finite, <= pi/2 and >= min_elevation_rad");
  }
  if (!(min_range_m >= 0.0)) return Status::InvalidArgument("min_range_m must be >= 0");
  if (!(max_range_m > min_range_m) || !std::isfinite(max_range_m)) {
    return Status::InvalidArgument("max_range_m must be finite and > min_range_m");
  }
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    return Status::InvalidArgument("rate_hz must be positive");
  }
  if (!(range_noise_m >= 0.0) || !std::isfinite(range_noise_m)) {
    return Status::InvalidArgument("range_noise_m must be finite and >= 0");
  }
  if (threads < 1 || threads > 64) return Status::InvalidArgument("threads must be in 1 .. 64");
  return Status::Ok();
}

LidarModel::LidarModel(const LidarOptions& options) : options_(options) {
  directions_S_.reserve(static_cast<size_t>(options.horizontal_beams) * options.vertical_beams);
  for (int r = 0; r < options.vertical_beams; ++r) {
    const double f = options.vertical_beams == 1 ? 0.5 : r / (options.vertical_beams - 1.0);
    const double el =
        options.min_elevation_rad + f * (options.max_elevation_rad - options.min_elevation_rad);
    for (int c = 0; c < options.horizontal_beams; ++c) {
      const double az = 2.0 * kPi * c / options.horizontal_beams;
      directions_S_.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                 std::sin(el));
    }
  }
}

LidarScan LidarModel::Scan(const World& world, const Eigen::Vector3d& p_W, double yaw_rad,
                           double t_s) {
  LidarScan scan;
  scan.t_s = t_s;
  scan.T_W_S = Eigen::Isometry3d::Identity();
  scan.T_W_S.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  scan.T_W_S.translation() = p_W;
  const Eigen::Matrix3d R_W_S = scan.T_W_S.linear();
  std::seed_seq seq{static_cast<uint32_t>(options_.seed),
                    static_cast<uint32_t>(options_.seed >> 32), static_cast<uint32_t>(scan_count_),
                    static_cast<uint32_t>(scan_count_ >> 32)};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> noise(0.0, 1.0);
  ++scan_count_;
  const int n = static_cast<int>(directions_S_.size());
  // Noise first, one draw per beam in beam order, so that the noise of one beam does not depend
  // on other beams' hits nor on the thread count.
  noise_m_.assign(n, 0.0);
  if (options_.range_noise_m > 0.0) {
    for (int i = 0; i < n; ++i) noise_m_[i] = noise(rng) * options_.range_noise_m;
  }
  directions_W_.resize(n);
  for (int i = 0; i < n; ++i) directions_W_[i] = R_W_S * directions_S_[i];
  hits_.resize(n);
  // The beams in chunks dealt round-robin to the threads (the rows differ in cost: the low ones
  // mostly end on the floor), every hit written by beam index.
  const int threads = std::max(1, std::min(options_.threads, n));
  const int chunk = std::max(1, (n + 8 * threads - 1) / (8 * threads));
  auto cast = [&](int part) {
    for (int begin = part * chunk; begin < n; begin += threads * chunk) {
      const int count = std::min(chunk, n - begin);
      world.CastRays(p_W, directions_W_.data() + begin, count, options_.max_range_m, t_s,
                     options_.layers, hits_.data() + begin);
    }
  };
  if (threads == 1) {
    cast(0);
  } else {
    // Helper threads are kept from scan to scan; a part whose helper cannot be started is cast
    // here.
    while (static_cast<int>(workers_.size()) < threads - 1) {
      workers_.push_back(std::make_unique<WorkerThread>());
    }
    std::vector<int> own_parts = {0};
    std::vector<WorkerThread*> started;
    for (int part = 1; part < threads; ++part) {
      WorkerThread* worker = workers_[part - 1].get();
      if (worker->Start([&cast, part] { cast(part); })) {
        started.push_back(worker);
      } else {
        own_parts.push_back(part);
      }
    }
    for (int part : own_parts) cast(part);
    for (WorkerThread* worker : started) worker->Wait();
  }
  scan.points_S.reserve(n);
  for (int i = 0; i < n; ++i) {
    const std::optional<WorldRayHit>& hit = hits_[i];
    if (!hit || hit->distance_m < options_.min_range_m) continue;
    const double range = std::max(0.0, hit->distance_m + noise_m_[i]);
    scan.points_S.push_back(range * directions_S_[i]);
  }
  return scan;
}

}  // namespace vantage
