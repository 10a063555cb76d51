// uavloc train --config F [--set k=v]... [--resume RUN_DIR]
#include <CLI/CLI.hpp>
#include <iostream>

#include "common/config.h"
#include "tools/commands.h"
#include "trainer/ppo_trainer.h"

namespace uavloc::cli {

int RunTrain(int argc, char** argv) {
  CLI::App app{"In-process recurrent-PPO training (world, agents and learner in one process)",
               "uavloc train"};
  std::string config_path, resume;
  std::vector<std::string> overrides;
  app.add_option("--config", config_path, "experiment config (text-format proto)")->required();
  app.add_option("--set", overrides, "override one field: a.b=value (repeatable)");
  app.add_option("--resume", resume, "continue the run in this directory from its checkpoint.pb");
  CLI11_PARSE(app, argc, argv);
  const proto::Config config = LoadConfig(config_path, overrides);
  PpoTrainer trainer(config, resume);
  trainer.Run();
  const EvalSummary s = trainer.FinalEvaluation();
  std::cout << "final: success " << 100 * s.success_rate << "% (" << s.wilson_low * 100 << "–"
            << s.wilson_high * 100 << "), avg steps " << s.avg_steps << ", steps/oracle "
            << s.steps_over_oracle << "  run: " << trainer.run_dir() << "\n";
  return 0;
}

}  // namespace uavloc::cli
