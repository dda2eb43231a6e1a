#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "segrefine/options_schema.h"
#include "segrefine/report_json.h"

namespace segrefine {
namespace {

std::string validation_message(const RefineOptions& options) {
  try {
    validate(options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(OptionsSchema, DefaultsAreValidAndReadBackThroughTheirSetters) {
  EXPECT_EQ(validation_message(RefineOptions()), "");
  std::set<std::string> names;
  for (const OptionSchema& o : refine_options_schema()) {
    EXPECT_TRUE(names.insert(o.name).second) << o.name;
    RefineOptions options;
    o.set(options, option_default(o));
    EXPECT_TRUE(o.get(options) == option_default(o)) << o.name;
    if (o.type == OptionType::Choice) EXPECT_FALSE(o.choices.empty()) << o.name;
  }
}

TEST(OptionsSchema, ValidateNamesTheOptionAndItsRequirement) {
  RefineOptions options;
  options.flow.band_rings = 2;
  EXPECT_EQ(validation_message(options), "band_rings must be at least 3");
  options = {};
  options.flow.max_steps = -2;
  EXPECT_EQ(validation_message(options), "max_steps must be -1 (automatic) or non-negative");
  options.flow.max_steps = -1;
  EXPECT_EQ(validation_message(options), "");
  options.flow.explicit_stability = 0;
  EXPECT_EQ(validation_message(options), "explicit_stability must lie in (0, 1]");
  options = {};
  options.flow.time_step = std::nan("");
  EXPECT_EQ(validation_message(options), "time_step must be finite and non-negative (0 = automatic)");
  options = {};
  options.flow.balloon = std::numeric_limits<double>::infinity();
  EXPECT_EQ(validation_message(options), "balloon must be finite");
  options = {};
  options.search.fidelity = -1;
  EXPECT_EQ(validation_message(options), "fidelity must lie in [0, 100]");
  options.search.fidelity = 1000;
  EXPECT_EQ(validation_message(options), "fidelity must lie in [0, 100]");
  options.search.fidelity.reset();  // None: automatic
  EXPECT_EQ(validation_message(options), "");
}

TEST(OptionsSchema, GammaSetsBothIndicatorsScale) {
  for (const OptionSchema& o : refine_options_schema()) {
    if (o.name != "gamma") continue;
    RefineOptions options;
    o.set(options, 2.5);
    EXPECT_EQ(options.concavity.gamma, 2.5);
    EXPECT_EQ(options.colour.gamma, 2.5);
  }
}

TEST(ReportJson, NonFiniteNumbersAreNull) {
  RefineResult result;
  result.report.energy_after = std::nan("");
  const std::string text = report_json(result);
  EXPECT_NE(text.find("\"energy_after\": null"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
}

}  // namespace
}  // namespace segrefine
