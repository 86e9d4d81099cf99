#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "common/status.h"

namespace prometheus {
class Counter;
class Gauge;
class Histogram;
class Registry;
}  // namespace prometheus

namespace flotilla::tools {

// A process's Prometheus endpoint: GET http://ADDRESS:PORT/metrics serves a prometheus-cpp
// registry in the text format. The HTTP side is a small responder thread of our own, not
// prometheus-cpp's CivetWeb exposer: CivetWeb cannot start its worker threads in a process
// that loads LibTorch (its fixed thread stack is below the minimum that LibTorch's static
// TLS imposes; README "Monitoring"). The mains feed it what the process already reports
// (ExportActorStatus, ExportLearnerProgress), so /metrics, --json and `flotilla top` agree. Totals
// are counters (`*_total`), levels are gauges; every series carries the run (and actor id) as
// labels.
class MetricsExporter {
 public:
  // Listens on address:port (127.0.0.1 unless the user chose otherwise); the error names
  // the address when it cannot.
  static Result<std::unique_ptr<MetricsExporter>> Start(const std::string& address, int port);
  ~MetricsExporter();

  // Sets the counter `name` (created on first use with `help`) to the total `value`.
  void Total(const std::string& name, const std::string& help,
             const std::map<std::string, std::string>& labels, double value);
  void Level(const std::string& name, const std::string& help,
             const std::map<std::string, std::string>& labels, double value);

  // Adds to the histogram `name` what the cumulative per-bucket `counts` (one more than
  // `bounds`) and `sum` gained since the last call.
  void Distribution(const std::string& name, const std::string& help,
                    const std::map<std::string, std::string>& labels,
                    const std::vector<double>& bounds, const std::vector<uint64_t>& counts,
                    double sum);

 private:
  MetricsExporter() = default;
  // The family `name` of the builder's metric type, registered on first use.
  template <typename Builder>
  auto& FamilyOf(Builder builder, const std::string& name, const std::string& help) {
    using Family = std::remove_reference_t<decltype(builder.Register(*registry_))>;
    auto it = families_.find(name);
    if (it == families_.end()) {
      it = families_.emplace(name, &builder.Name(name).Help(help).Register(*registry_)).first;
    }
    return *static_cast<Family*>(it->second);
  }

  void Serve();
  void Answer(int connection);

  std::shared_ptr<prometheus::Registry> registry_;
  int listen_fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread server_;
  std::map<std::string, void*> families_;  // name -> prometheus::Family<Counter|Gauge>*
  std::map<std::string, prometheus::Counter*> counters_;  // name + labels -> series
  std::map<std::string, prometheus::Gauge*> gauges_;
  struct Seen {
    prometheus::Histogram* series;
    std::vector<uint64_t> counts;
    double sum;
  };
  std::map<std::string, Seen> histograms_;
};

}  // namespace flotilla::tools
