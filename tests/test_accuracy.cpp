// Regression guard on real data: the single-IMU filter with the shipped defaults on
// the six BROAD trials (Laidig et al., Data 6(7), 2021, CC BY 4.0). Target of the
// foundation issue: mean RMSE ≤ 1.3°, every trial ≤ 2.5° (VQF: 1.27°, Madgwick 2.53°).
#include <catch2/catch.hpp>

#include <filesystem>

#include "ftimu/io/formats/config_loader.hpp"
#include "ftimu/io/replay/evaluation.hpp"

using namespace ftimu;

TEST_CASE("on the BROAD trials the shipped defaults stay within the accuracy target",
          "[accuracy][data]") {
  const std::string broad = io::default_data_dir() + "/broad";
  INFO("data folder: " << broad << " (tests/data of the repository, or $FTIMU_DATA_DIR)");
  REQUIRE(std::filesystem::exists(broad));
  const Config config = io::load_config(std::string(FTIMU_SOURCE_DIR) + "/config/ftimu.yaml");
  double sum = 0.0;
  int n = 0;
  for (const std::string& dir : io::broad_trials(broad)) {
    const io::TrialResult r = io::evaluate_broad_trial(dir, config.filter);
    const double deg = r.error.rmse_rad * 180.0 / kPi;
    INFO(r.name << ": " << deg << " deg");
    CHECK(deg <= 2.5);
    sum += deg;
    ++n;
  }
  REQUIRE(n == 6);
  CHECK(sum / n <= 1.3);
}
