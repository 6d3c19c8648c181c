#include "register_all.hpp"

#include "io/register.hpp"
#include "localization/register.hpp"
#include "mapping/register.hpp"
#include "nmea/register.hpp"
#include "odometry/register.hpp"
#include "perception/register.hpp"
#include "sim/core/register.hpp"
#include "velodyne/register.hpp"

namespace navgraph {

void RegisterAllNodes(engine::Registry& registry) {
  io::RegisterIoNodes(registry);
  perception::RegisterPerceptionNodes(registry);
  localization::RegisterLocalizationNodes(registry);
  mapping::RegisterMappingNodes(registry);
  velodyne::RegisterVelodyneNodes(registry);
  nmea::RegisterGnssNodes(registry);
  odometry::RegisterOdometryNodes(registry);
  sim::RegisterSimNodes(registry);
}

}  // namespace navgraph
