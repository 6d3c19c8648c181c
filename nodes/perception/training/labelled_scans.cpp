#include "perception/training/labelled_scans.hpp"

#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <stdexcept>

#include "localization/deskew.hpp"
#include "navgraph/engine/node.hpp"
#include "navgraph/log/codec.hpp"
#include "navgraph/log/mcap.hpp"
#include "navgraph/msgs/eigen.hpp"
#include "velodyne/hdl32e.hpp"

namespace navgraph::perception {
namespace {

using msgs::ToIsometry;

struct StampedPose {
  int64_t stamp_ns;
  Eigen::Isometry3d pose;
};

// The pose at `stamp` from the two around it (linear in translation, slerp in rotation).
bool PoseAt(const std::deque<StampedPose>& poses, int64_t stamp, Eigen::Isometry3d* out) {
  if (poses.empty() || stamp < poses.front().stamp_ns || stamp > poses.back().stamp_ns) {
    return false;
  }
  size_t hi = 0;
  while (poses[hi].stamp_ns < stamp) ++hi;
  if (poses[hi].stamp_ns == stamp || hi == 0) {
    *out = poses[hi].pose;
    return true;
  }
  const StampedPose& a = poses[hi - 1];
  const StampedPose& b = poses[hi];
  const double s = double(stamp - a.stamp_ns) / double(b.stamp_ns - a.stamp_ns);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = (1 - s) * a.pose.translation() + s * b.pose.translation();
  t.linear() = Eigen::Quaterniond(a.pose.rotation())
                   .slerp(s, Eigen::Quaterniond(b.pose.rotation()))
                   .toRotationMatrix();
  *out = t;
  return true;
}

template <class T>
std::shared_ptr<const T> Nearest(const std::deque<std::shared_ptr<const T>>& q, int64_t stamp) {
  std::shared_ptr<const T> best;
  int64_t best_d = INT64_MAX;
  for (const auto& m : q) {
    const int64_t d = std::llabs(m->header.stamp_ns - stamp);
    if (d < best_d) {
      best_d = d;
      best = m;
    }
  }
  return best;
}

}  // namespace

ClusterTruth TruthOf(const LabelledScan& scan, std::span<const uint32_t> index_map,
                     std::span<const uint32_t> cluster) {
  ClusterTruth t;
  t.points = static_cast<uint32_t>(cluster.size());
  if (cluster.empty()) return t;
  std::map<uint16_t, uint32_t> by_label;
  std::map<uint32_t, uint32_t> by_instance;
  for (uint32_t k : cluster) {
    const uint32_t i = index_map.empty() ? k : index_map[k];
    const uint16_t l = scan.labels[i];
    ++by_label[l];
    ++by_instance[scan.instances[i]];
    if (l == static_cast<uint16_t>(msgs::PointLabel::kPedestrian)) ++t.pedestrian_points;
  }
  uint32_t best = 0;
  for (auto [l, n] : by_label) {
    if (n > best) {
      best = n;
      t.label = l;
    }
  }
  t.purity = float(best) / float(cluster.size());
  best = 0;
  for (auto [id, n] : by_instance) {
    if (n > best) {
      best = n;
      t.instance = id;
    }
  }
  t.instance_share = float(best) / float(cluster.size());
  return t;
}

LabelledScanStats ReadLabelledScans(const std::filesystem::path& log,
                                    const LabelledScanConfig& config,
                                    const std::function<bool(LabelledScan&)>& fn) {
  log::McapReader reader(log, log::OpenOptions{.verify_data_section_crc = false});
  bool has_packets = false, has_labels = false;
  for (const auto& [id, ch] : reader.channels()) {
    has_packets |= ch.topic == config.packets_topic;
    has_labels |= ch.topic == config.labels_topic;
  }
  if (!has_packets || !has_labels) {
    throw std::runtime_error(log.string() + ": not a simulated log with ground truth (needs " +
                             config.packets_topic + " and " + config.labels_topic + ")");
  }
  localization::DeskewConfig deskew;
  deskew.track_width = config.track_width;
  deskew.mount_x = config.mount.x();
  deskew.mount_y = config.mount.y();
  deskew.mount_yaw = config.mount_yaw;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = config.mount;
  mount.linear() = Eigen::AngleAxisd(config.mount_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();

  velodyne::RevolutionAssembler assembler({}, {});
  std::vector<velodyne::Revolution> done;
  std::map<int64_t, velodyne::Revolution> clouds;
  std::map<int64_t, std::shared_ptr<const msgs::PointLabels>> labels;
  std::deque<StampedPose> poses;
  std::deque<std::shared_ptr<const msgs::WheelOdometry>> odometry;
  std::deque<std::shared_ptr<const msgs::Imu>> imu;
  LabelledScanStats stats;
  uint64_t revolution = 0;
  bool stop = false;

  auto decode = [&](const log::MessageView& m) -> std::shared_ptr<msgs::Message> {
    const log::MessageCodec* codec =
        m.schema ? log::FindCodec(m.schema->name, m.channel->message_encoding) : nullptr;
    if (!codec) return nullptr;
    return codec->Decode(m.data);
  };
  // Delivers the paired revolutions whose stamp is at least `settle` before `now`.
  auto deliver = [&](int64_t now, int64_t settle) {
    while (!stop && !clouds.empty() && clouds.begin()->first + settle <= now) {
      auto node = clouds.extract(clouds.begin());
      velodyne::Revolution& rev = node.mapped();
      const int64_t stamp = node.key();
      auto lit = labels.find(stamp);
      const uint64_t index = revolution++;
      if (lit == labels.end() || lit->second->labels.size() != rev.cloud.points.size()) {
        ++stats.unlabelled;
        continue;
      }
      std::shared_ptr<const msgs::PointLabels> l = lit->second;
      labels.erase(labels.begin(), std::next(lit));
      if (index < uint64_t(config.skip) || (index - config.skip) % config.every != 0) continue;
      LabelledScan scan;
      scan.index = index;
      scan.cloud = std::move(rev.cloud);
      scan.labels = l->labels;
      scan.instances = l->instances;
      Eigen::Isometry3d base;
      if (PoseAt(poses, stamp, &base)) {
        scan.sensor_to_world = base * mount;
        scan.has_pose = true;
      }
      if (config.deskew && !scan.cloud.points.empty()) {
        const int64_t mid = stamp + 50'000'000;
        localization::PlanarMotion motion;
        if (auto o = Nearest(odometry, mid)) {
          motion =
              localization::MotionFromWheels(o->left_speed, o->right_speed, config.track_width);
        }
        if (auto g = Nearest(imu, mid)) motion.yaw_rate = g->angular_velocity[2];
        localization::Deskew(deskew, motion, scan.cloud.points);
      }
      ++stats.delivered;
      if (!fn(scan)) stop = true;
      if (config.max_scans >= 0 && stats.delivered >= uint64_t(config.max_scans)) stop = true;
    }
    // Keep only what later revolutions can still need.
    const int64_t keep_from = now - 2'000'000'000;
    while (poses.size() > 2 && poses[1].stamp_ns < keep_from) poses.pop_front();
    while (!odometry.empty() && odometry.front()->header.stamp_ns < keep_from) odometry.pop_front();
    while (!imu.empty() && imu.front()->header.stamp_ns < keep_from) imu.pop_front();
    while (!labels.empty() && labels.begin()->first < keep_from - 2'000'000'000) {
      labels.erase(labels.begin());
    }
  };

  int64_t now = 0;
  reader.ReadMessages({}, [&](const log::MessageView& m) {
    const std::string& topic = m.channel->topic;
    now = std::max<int64_t>(now, static_cast<int64_t>(m.log_time));
    if (topic == config.packets_topic) {
      auto p = std::static_pointer_cast<const msgs::RawPacket>(decode(m));
      if (p) {
        done.clear();
        assembler.Add(p->data, p->header.stamp_ns, &done);
        for (auto& r : done) {
          ++stats.revolutions;
          const int64_t s = r.cloud.header.stamp_ns;
          clouds.emplace(s, std::move(r));
        }
      }
    } else if (topic == config.labels_topic) {
      if (auto l = std::static_pointer_cast<const msgs::PointLabels>(decode(m))) {
        labels[l->header.stamp_ns] = l;
      }
    } else if (topic == config.pose_topic) {
      if (auto p = std::static_pointer_cast<const msgs::PoseStamped>(decode(m))) {
        if (poses.empty() || p->header.stamp_ns > poses.back().stamp_ns) {
          poses.push_back({p->header.stamp_ns, ToIsometry(p->pose)});
        }
      }
    } else if (topic == config.odometry_topic) {
      if (auto o = std::static_pointer_cast<const msgs::WheelOdometry>(decode(m))) {
        odometry.push_back(o);
      }
    } else if (topic == config.imu_topic) {
      if (auto g = std::static_pointer_cast<const msgs::Imu>(decode(m))) imu.push_back(g);
    }
    deliver(now, 400'000'000);
    return !stop;
  });
  deliver(INT64_MAX / 2, 0);
  return stats;
}

}  // namespace navgraph::perception
