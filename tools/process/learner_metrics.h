#pragma once

#include <string>

#include "learner/progress.h"
#include "tools/process/metrics_exporter.h"

namespace flotilla::tools {

// The learner's series (flotilla_learner_*, flotilla_transitions_received_total,
// flotilla_policy_lag_updates) from one progress record.
void ExportLearnerProgress(const learner::ProgressRecord& r, const std::string& run,
                           MetricsExporter* m);

}  // namespace flotilla::tools
