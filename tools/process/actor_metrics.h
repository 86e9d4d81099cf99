#pragma once

#include "idl/messages.h"
#include "tools/process/metrics_exporter.h"

namespace flotilla::tools {

// The actor's series (flotilla_actor_*) from one ActorStatus.
void ExportActorStatus(const flotilla_msg_ActorStatus& s, MetricsExporter* m);

}  // namespace flotilla::tools
