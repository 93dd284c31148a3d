// vantage-fly --connect against a model of PX4's offboard behaviour (tests/runtime/fake_px4.h)
// over real UDP on loopback, in real time, with LiDAR scans on the sensor channel: the
// hand-shake, the flight, the hand-back at the time limit, the telemetry log, and the pre-arm
// refusals (no LiDAR, far from the start). docs/onboard.md.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/common/angles.h"
#include "core/common/errors.h"
#include "formats/mission_json.h"
#include "formats/sensor_channel.h"
#include "formats/tlog.h"
#include "runtime/link.h"
#include "runtime/mavlink_vehicle.h"
#include "tests/runtime/fake_px4.h"
#include "tests/system/run_binary.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
const std::string kSource = VANTAGE_SOURCE_DIR;
const std::string kFly = std::string(VANTAGE_BINARY_DIR) + "/runtime/vantage-fly";

// A free UDP port pair on loopback: binds, so a parallel test cannot take it in between.
std::unique_ptr<ByteLink> ListenOnFreePort(int first, int* port) {
  for (*port = first; *port < first + 200; ++*port) {
    try {
      return OpenLink(ParseLinkUrl("udpin://127.0.0.1:" + std::to_string(*port), "test"), "test");
    } catch (const InputError&) {
    }
  }
  return nullptr;
}

int FreePort(int first) {
  int port = 0;
  ListenOnFreePort(first, &port);  // Closed again at once: free for vantage-fly.
  return port;
}

struct Flight {
  int exit_code = -1;
  std::string output;
  testing::FakePx4* px4 = nullptr;
};

class FlyMavlinkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vantage_fly_mavlink_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const char* name : {"office_floor.mission.json", "office_floor.mission.reference.bt"}) {
      fs::copy_file(kSource + "/samples/missions/" + name, dir_ / name);
    }
    mission_file_ = (dir_ / "office_floor.mission.json").string();
    const Mission mission =
        MissionFromJson(system_test::ReadText(mission_file_), "office_floor.mission.json");
    start_W_ = mission.start_p_W;
  }
  void TearDown() override {
    if (std::getenv("VANTAGE_KEEP_TEST_DIR") == nullptr) fs::remove_all(dir_);
  }

  // Runs vantage-fly with `args` against the PX4 model placed at `p_W`; sends LiDAR scans when
  // `lidar`. Returns when vantage-fly exits (or after `limit_s`, killing it).
  Flight Fly(const std::string& args, const Eigen::Vector3d& p_W, bool lidar, double limit_s) {
    int px4_port = 0;
    std::unique_ptr<ByteLink> px4_link = ListenOnFreePort(47500 + (::getpid() % 50) * 4, &px4_port);
    EXPECT_TRUE(px4_link);
    const int sensor_port = FreePort(px4_port + 1000);
    px4_ = std::make_unique<testing::FakePx4>(std::move(px4_link));
    px4_->p_ned = EnuToNed(p_W);
    if (configure_) configure_(px4_.get());
    std::unique_ptr<ByteLink> lidar_link =
        OpenLink(ParseLinkUrl("udp://127.0.0.1:" + std::to_string(sensor_port), "test"), "test");
    const fs::path out = dir_ / "output.txt";
    const std::string cmd = "exec " + kFly + " " + mission_file_ +
                            " --connect udp://127.0.0.1:" + std::to_string(px4_port) +
                            " --sensors udpin://127.0.0.1:" + std::to_string(sensor_port) + " " +
                            args + " > " + out.string() + " 2>&1";
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    Flight flight;
    flight.px4 = px4_.get();
    const auto start = std::chrono::steady_clock::now();
    uint32_t scan_sequence = 0;
    double last_scan_s = -1.0;
    int status = 0;
    for (;;) {
      const double now_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      px4_->Step(now_s);
      if (lidar && now_s - last_scan_s >= 0.1) {
        // A ring of returns on the floor around the vehicle, in the sensor frame (the sensor
        // at the vehicle, level): what a LiDAR sees of the floor.
        SensorScan scan;
        scan.t_s = now_s;
        const Eigen::Vector3d p = NedToEnu(px4_->p_ned);
        scan.T_WS = Eigen::Translation3d(p) * Eigen::Isometry3d::Identity();
        for (int i = 0; i < 200; ++i) {
          const double a = 2.0 * kPi * i / 200.0;
          scan.points_S.emplace_back(static_cast<float>(1.5 * std::cos(a)),
                                     static_cast<float>(1.5 * std::sin(a)),
                                     static_cast<float>(-p.z() + 0.02));
        }
        for (const std::vector<uint8_t>& d : EncodeScan(scan, scan_sequence++)) {
          lidar_link->Send(d.data(), d.size());
        }
        last_scan_s = now_s;
      }
      if (signal_after_engaged_ != 0 && px4_->armed && signal_at_s_ < 0.0) {
        signal_at_s_ = now_s + 1.0;  // One second into the flight.
      }
      if (signal_at_s_ >= 0.0 && now_s >= signal_at_s_ && !signalled_) {
        ::kill(pid, signal_after_engaged_);  // The shell exec'd vantage-fly: pid is it.
        signalled_ = true;
      }
      if (::waitpid(pid, &status, WNOHANG) == pid) break;
      if (now_s > limit_s) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        ADD_FAILURE() << "vantage-fly did not finish in " << limit_s << " s";
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    flight.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    flight.output = system_test::ReadText(out);
    return flight;
  }

  fs::path dir_;
  std::string mission_file_;
  Eigen::Vector3d start_W_;
  std::unique_ptr<testing::FakePx4> px4_;
  std::function<void(testing::FakePx4*)> configure_;
  int signal_after_engaged_ = 0;  ///< Sent to vantage-fly 1 s after arming, if not 0.
  double signal_at_s_ = -1.0;
  bool signalled_ = false;
};

TEST_F(FlyMavlinkTest, EngagesFliesAndHandsBackAtTheTimeLimit) {
  const std::string tlog = (dir_ / "flight.tlog").string();
  const std::string log = (dir_ / "flight.jsonl").string();
  // On the floor below the mission's start: the executor climbs to the start pose.
  const Eigen::Vector3d ground_W(start_W_.x(), start_W_.y(), 0.0);
  const Flight f = Fly("--max-time-s 3 --tlog " + tlog + " --log " + log, ground_W, true, 60.0);
  EXPECT_EQ(f.exit_code, 1) << f.output;  // Stopped by the time limit, not done.
  EXPECT_NE(f.output.find("armed in OFFBOARD"), std::string::npos) << f.output;
  EXPECT_NE(f.output.find("stopped (time limit)"), std::string::npos) << f.output;
  // The hand-shake in order, then Position mode at the end (the autopilot holds).
  const std::vector<uint16_t>& c = f.px4->commands;
  ASSERT_GE(c.size(), 4u) << f.output;
  EXPECT_EQ(c[0], mavlink::kMavCmdSetMessageInterval);
  EXPECT_EQ(c[1], mavlink::kMavCmdDoSetMode);
  EXPECT_EQ(c[2], mavlink::kMavCmdComponentArmDisarm);
  EXPECT_EQ(c.back(), mavlink::kMavCmdDoSetMode);
  EXPECT_EQ(f.px4->main_mode, mavlink::kPx4MainModePosition);
  EXPECT_TRUE(f.px4->armed);
  EXPECT_GE(f.px4->offboard_since_s - f.px4->first_setpoint_s, 1.0);
  // Setpoints streamed at the control rate, and the vehicle climbed (NED z goes negative).
  EXPECT_GT(f.px4->setpoints, 150);
  EXPECT_LT(f.px4->p_ned.z(), -0.3) << f.output;
  EXPECT_GE(f.px4->heartbeats_from_companion, 3);
  // Both logs written whole, nothing left over.
  std::ifstream in(tlog, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  bool complete = false;
  const std::vector<TlogRecord> records = ParseTlog(bytes, &complete);
  EXPECT_TRUE(complete);
  EXPECT_GT(static_cast<int>(records.size()), f.px4->setpoints);  // Sent and received.
  EXPECT_NE(system_test::ReadText(log).find("\"vehicle\":\"mavlink\""), std::string::npos);
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_NE(e.path().extension(), ".tmp") << "left behind: " << e.path();
  }
}

TEST_F(FlyMavlinkTest, KeepsItsLogsWhenArmingIsDenied) {
  configure_ = [](testing::FakePx4* px4) { px4->deny_arm = true; };
  const std::string tlog = (dir_ / "denied.tlog").string();
  const std::string log = (dir_ / "denied.jsonl").string();
  const Eigen::Vector3d ground_W(start_W_.x(), start_W_.y(), 0.0);
  const Flight f = Fly("--tlog " + tlog + " --log " + log, ground_W, true, 60.0);
  EXPECT_EQ(f.exit_code, 1) << f.output;
  EXPECT_NE(f.output.find("could not engage OFFBOARD: the autopilot refused arming: denied"),
            std::string::npos)
      << f.output;
  EXPECT_FALSE(f.px4->armed);
  EXPECT_EQ(f.px4->commands.back(), mavlink::kMavCmdDoSetMode);  // Handed back.
  // The record of what the autopilot answered is what one needs to find out why.
  EXPECT_GT(fs::file_size(tlog), 1000u);
  EXPECT_TRUE(fs::exists(log));
  EXPECT_FALSE(fs::exists(tlog + ".tmp"));
}

TEST_F(FlyMavlinkTest, CtrlCHandsControlBackAndKeepsTheLogs) {
  signal_after_engaged_ = SIGINT;
  const std::string tlog = (dir_ / "int.tlog").string();
  const std::string log = (dir_ / "int.jsonl").string();
  const Eigen::Vector3d ground_W(start_W_.x(), start_W_.y(), 0.0);
  const Flight f = Fly("--tlog " + tlog + " --log " + log, ground_W, true, 60.0);
  EXPECT_TRUE(signalled_);
  EXPECT_EQ(f.exit_code, 130) << f.output;
  EXPECT_NE(f.output.find("control handed back to the autopilot (Position mode)"),
            std::string::npos)
      << f.output;
  EXPECT_EQ(f.px4->main_mode, mavlink::kPx4MainModePosition);  // PX4 holds; the pilot has it.
  EXPECT_GT(fs::file_size(tlog), 1000u);                       // A real flight's record stays.
  EXPECT_NE(system_test::ReadText(log).find("\"type\":\"summary\""), std::string::npos);
}

TEST_F(FlyMavlinkTest, RefusesToArmWithoutLidar) {
  const Flight f = Fly("--prearm-timeout-s 2", start_W_, false, 30.0);
  EXPECT_EQ(f.exit_code, 2) << f.output;
  EXPECT_NE(f.output.find("vantage-fly: error: "), std::string::npos) << f.output;
  EXPECT_NE(f.output.find("no LiDAR scan arrived"), std::string::npos) << f.output;
  EXPECT_FALSE(f.px4->armed);
  for (uint16_t c : f.px4->commands) EXPECT_NE(c, mavlink::kMavCmdComponentArmDisarm);
}

TEST_F(FlyMavlinkTest, RefusesToArmFarFromTheStart) {
  const Flight f = Fly("--prearm-timeout-s 5", start_W_ + Eigen::Vector3d(3, 0, 0), true, 30.0);
  EXPECT_EQ(f.exit_code, 2) << f.output;
  EXPECT_NE(f.output.find("from the mission's start"), std::string::npos) << f.output;
  EXPECT_FALSE(f.px4->armed);
}

TEST_F(FlyMavlinkTest, RefusesWithoutAnAutopilot) {
  const int port = FreePort(47900 + (::getpid() % 50));
  const system_test::RunResult r = system_test::RunBinary(
      kFly, mission_file_ + " --connect udp://127.0.0.1:" + std::to_string(port) +
                " --prearm-timeout-s 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no autopilot heartbeat"), std::string::npos) << r.output;
}

TEST_F(FlyMavlinkTest, NeedsAVehicle) {
  const system_test::RunResult r = system_test::RunBinary(kFly, mission_file_);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--connect URL"), std::string::npos) << r.output;
  const system_test::RunResult bad =
      system_test::RunBinary(kFly, mission_file_ + " --connect tcp://x:1");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("unknown scheme"), std::string::npos) << bad.output;
}

// --deterministic lifts the solvers' wall-clock caps: for a lockstep SITL pair, never for a
// vehicle on a serial link. The refusal comes before the port is opened.
TEST_F(FlyMavlinkTest, RefusesDeterministicSolversOnASerialLink) {
  const system_test::RunResult r = system_test::RunBinary(
      kFly, mission_file_ + " --connect serial:///dev/ttyVantageNone:921600 --deterministic");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not for a serial link"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace vantage
