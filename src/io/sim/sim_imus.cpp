#include "ftimu/io/sim/sim_imus.hpp"

namespace ftimu::io {

SimulatedImus::SimulatedImus(sim::Scenario scenario, int imus, ImuProtocol protocol) {
  scenario.imus = imus;
  source_ = make_flight_source(scenario, /*loop=*/true);
  std::vector<EmuLink*> links;
  std::vector<ImuFrameEncoderOptions> enc;
  for (int i = 0; i < imus; ++i) {
    links_.push_back(EmuLink::pty());
    paths_.push_back(links_.back()->path());
    links.push_back(links_.back().get());
    ImuFrameEncoderOptions o;
    o.protocol = protocol;
    o.sysid = 1;
    o.compid = static_cast<std::uint8_t>(1 + i);
    o.imu_id = static_cast<std::uint8_t>(i);
    enc.push_back(o);
  }
  emulator_ = std::make_unique<ImuEmulator>(*source_, links, enc, 1.0);
}

SimulatedImus::~SimulatedImus() {
  stop();
}

void SimulatedImus::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { emulator_->run(stop_); });
}

void SimulatedImus::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace ftimu::io
