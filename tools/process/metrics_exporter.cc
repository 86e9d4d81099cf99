#include "tools/process/metrics_exporter.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

namespace flotilla::tools {
namespace {

std::string SeriesKey(const std::string& name, const std::map<std::string, std::string>& labels) {
  std::string k = name;
  for (const auto& [key, value] : labels) k += "|" + key + "=" + value;
  return k;
}

}  // namespace

Result<std::unique_ptr<MetricsExporter>> MetricsExporter::Start(const std::string& address,
                                                                int port) {
  std::unique_ptr<MetricsExporter> m(new MetricsExporter());
  m->registry_ = std::make_shared<prometheus::Registry>();
  const std::string where = address + ":" + std::to_string(port);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<uint16_t>(port));
  if (inet_pton(AF_INET, address.c_str(), &sa.sin_addr) != 1) {
    return Status::BadInput("--metrics-address: '" + address + "' is not an IPv4 address");
  }
  m->listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  setsockopt(m->listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (m->listen_fd_ < 0 || bind(m->listen_fd_, reinterpret_cast<sockaddr*>(&sa), sizeof(sa)) != 0 ||
      listen(m->listen_fd_, 16) != 0) {
    return Status::BadInput("--metrics-port: cannot listen on " + where + ": " +
                            std::strerror(errno));
  }
  m->server_ = std::thread([raw = m.get()] { raw->Serve(); });
  return m;
}

MetricsExporter::~MetricsExporter() {
  stop_ = true;
  if (server_.joinable()) server_.join();
  if (listen_fd_ >= 0) close(listen_fd_);
}

void MetricsExporter::Serve() {
  while (!stop_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (poll(&p, 1, 200) <= 0) continue;  // wakes up to see stop_
    const int c = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) continue;
    Answer(c);
    close(c);
  }
}

void MetricsExporter::Answer(int connection) {
  // One request per connection (Connection: close); only the request line matters.
  timeval tv{2, 0};
  setsockopt(connection, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  char buf[2048];
  std::string request;
  while (request.find("\r\n\r\n") == std::string::npos && request.size() < 16384) {
    const ssize_t n = recv(connection, buf, sizeof(buf), 0);
    if (n <= 0) break;
    request.append(buf, static_cast<size_t>(n));
  }
  std::string status = "200 OK", body;
  if (request.rfind("GET /metrics", 0) == 0) {
    std::ostringstream out;
    prometheus::TextSerializer().Serialize(out, registry_->Collect());
    body = out.str();
  } else {
    status = "404 Not Found";
    body = "flotilla serves /metrics only\n";
  }
  const std::string response = "HTTP/1.1 " + status +
                               "\r\nContent-Type: text/plain; version=0.0.4; charset=utf-8"
                               "\r\nContent-Length: " +
                               std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
  size_t sent = 0;
  while (sent < response.size()) {
    const ssize_t n =
        send(connection, response.data() + sent, response.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
}

void MetricsExporter::Total(const std::string& name, const std::string& help,
                            const std::map<std::string, std::string>& labels, double value) {
  const std::string key = SeriesKey(name, labels);
  auto it = counters_.find(key);
  if (it == counters_.end()) {
    auto& family = FamilyOf(prometheus::BuildCounter(), name, help);
    it = counters_.emplace(key, &family.Add(labels)).first;
  }
  // The process's totals only grow within one life; a restart begins at 0 again, which
  // Prometheus' rate() reads as a counter reset.
  const double delta = value - it->second->Value();
  if (delta > 0) it->second->Increment(delta);
}

void MetricsExporter::Level(const std::string& name, const std::string& help,
                            const std::map<std::string, std::string>& labels, double value) {
  const std::string key = SeriesKey(name, labels);
  auto it = gauges_.find(key);
  if (it == gauges_.end()) {
    auto& family = FamilyOf(prometheus::BuildGauge(), name, help);
    it = gauges_.emplace(key, &family.Add(labels)).first;
  }
  it->second->Set(value);
}

void MetricsExporter::Distribution(const std::string& name, const std::string& help,
                                   const std::map<std::string, std::string>& labels,
                                   const std::vector<double>& bounds,
                                   const std::vector<uint64_t>& counts, double sum) {
  const std::string key = SeriesKey(name, labels);
  auto it = histograms_.find(key);
  if (it == histograms_.end()) {
    auto& family = FamilyOf(prometheus::BuildHistogram(), name, help);
    it = histograms_
             .emplace(key, Seen{&family.Add(labels, bounds),
                                std::vector<uint64_t>(counts.size(), 0), 0.0})
             .first;
  }
  Seen& seen = it->second;
  if (counts.size() != seen.counts.size()) return;
  std::vector<double> increments(counts.size(), 0.0);
  bool any = false;
  for (size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] > seen.counts[i]) {
      increments[i] = static_cast<double>(counts[i] - seen.counts[i]);
      any = true;
    }
  }
  if (!any) return;
  seen.series->ObserveMultiple(increments, sum > seen.sum ? sum - seen.sum : 0.0);
  seen.counts = counts;
  seen.sum = sum;
}

}  // namespace flotilla::tools
