#pragma once

// The sensor channel's receiving end (docs/onboard.md): LiDAR scans and obstacle tracks in
// datagrams over a link, reassembled by formats/sensor_channel.h and handed to the executor.

#include <memory>

#include "core/flight/vehicle_interface.h"
#include "runtime/link.h"
#include "runtime/mavlink_vehicle.h"

namespace vantage {

class SensorChannelDecoder;

class SensorChannelSource : public SensorSource {
 public:
  explicit SensorChannelSource(std::unique_ptr<ByteLink> link);
  ~SensorChannelSource() override;
  /// The newest complete scan since the last call. Its time is when it was received on the
  /// loop clock (`now_s`): the sender's clock is not assumed to be synchronised.
  bool PollPointCloud(double now_s, PointCloudInput* cloud) override;
  /// The newest tracks since the last call, stamped as above.
  bool PollObstacles(double now_s, DynamicObstacleInput* obstacles) override;
  /// Datagrams read and dropped so far (for the flight log's summary).
  int64_t datagrams() const { return datagrams_; }
  int64_t dropped() const { return dropped_; }
  /// Wall time (steady clock, seconds) at which the datagram completing the scan last handed
  /// out by PollPointCloud was read; < 0 before the first.
  double last_scan_completed_wall_s() const override { return handed_completed_wall_s_; }

 private:
  void Drain();
  std::unique_ptr<ByteLink> link_;
  std::unique_ptr<SensorChannelDecoder> decoder_;
  int64_t datagrams_ = 0;
  int64_t dropped_ = 0;
  double newest_completed_wall_s_ = -1.0;
  double handed_completed_wall_s_ = -1.0;
};

}  // namespace vantage
