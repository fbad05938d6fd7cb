// `doac review RUN --out review.html`: the mission review page of a replay,
// simulator or flight folder, one self-contained HTML file that opens from
// disk (ui/review.h).
#include <cstdio>
#include <memory>
#include <string>

#include "apps/doac/command.h"
#include "ui/review.h"

namespace doac::app {
namespace cmd_review {

void Setup(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "review",
      "Write the mission review page (timeline, plan view, capture gallery, summary) of a run");
  auto run = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("review.html");
  sub->add_option("RUN", *run, "output folder of doac replay, sim or fly")->required();
  sub->add_option("--out", *out, "the HTML file to write")->capture_default_str();
  sub->callback([run, out] {
    ui::WriteReview(*run, *out);
    std::printf("review: %s\n", out->c_str());
  });
}

}  // namespace cmd_review

DOAC_COMMAND(review, cmd_review::Setup);

}  // namespace doac::app
