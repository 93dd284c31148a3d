#include "runtime/sensor_channel_source.h"

#include <chrono>
#include <optional>
#include <utility>
#include <vector>

#include "formats/sensor_channel.h"

namespace vantage {

SensorChannelSource::SensorChannelSource(std::unique_ptr<ByteLink> link)
    : link_(std::move(link)), decoder_(std::make_unique<SensorChannelDecoder>()) {}

SensorChannelSource::~SensorChannelSource() = default;

void SensorChannelSource::Drain() {
  std::vector<uint8_t> buffer(kSensorChannelMaxDatagramBytes);
  // Bounded per tick so that a flood cannot stall the control loop.
  for (int i = 0; i < 4000; ++i) {
    const size_t n = link_->Receive(buffer.data(), buffer.size());
    if (n == 0) break;
    ++datagrams_;
    const SensorChannelPush result = decoder_->Push(buffer.data(), n);
    if (IsDropped(result)) ++dropped_;
    if (result == SensorChannelPush::kCompleted) {
      newest_completed_wall_s_ =
          std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
              .count();
    }
  }
}

bool SensorChannelSource::PollPointCloud(double now_s, PointCloudInput* cloud) {
  Drain();
  std::optional<SensorScan> newest;
  while (std::optional<SensorScan> scan = decoder_->PopScan()) newest = std::move(scan);
  if (!newest.has_value()) return false;
  // Scans and tracks share the stamp: close enough for a latency figure.
  handed_completed_wall_s_ = newest_completed_wall_s_;
  cloud->t_s = now_s;
  cloud->T_WS = newest->T_WS;
  cloud->points_S.clear();
  cloud->points_S.reserve(newest->points_S.size());
  for (const Eigen::Vector3f& p : newest->points_S) cloud->points_S.push_back(p.cast<double>());
  return true;
}

bool SensorChannelSource::PollObstacles(double now_s, DynamicObstacleInput* obstacles) {
  Drain();
  std::optional<SensorTracks> newest;
  while (std::optional<SensorTracks> tracks = decoder_->PopTracks()) newest = std::move(tracks);
  if (!newest.has_value()) return false;
  obstacles->t_s = now_s;
  obstacles->tracks.clear();
  for (const SensorTrack& t : newest->tracks) {
    DynamicObstacleTrack track;
    track.track_id = t.id;
    track.center_W = t.center_W.cast<double>();
    track.velocity_W = t.velocity_W.cast<double>();
    track.half_size_m = t.half_size_m.cast<double>();
    obstacles->tracks.push_back(track);
  }
  return true;
}

}  // namespace vantage
