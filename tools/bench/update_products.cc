#include "tools/bench/update_products.h"

#include <cstddef>

namespace flotilla::tools {
namespace {

std::vector<int64_t> Widths(int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
  std::vector<int64_t> w = {in};
  w.insert(w.end(), hidden.begin(), hidden.end());
  w.push_back(out);
  return w;
}

// `times` forward passes of the network with these layer widths.
void Forward(const std::vector<int64_t>& w, int64_t rows, int64_t times,
             std::vector<UpdateProduct>* out) {
  for (std::size_t l = 0; l + 1 < w.size(); ++l) {
    out->push_back({false, rows, w[l + 1], w[l], false, times});
  }
}

// `times` backward passes: the weight gradients when `weights`, and the input gradients of
// every layer above the first.
void Backward(const std::vector<int64_t>& w, int64_t rows, bool weights, int64_t times,
              std::vector<UpdateProduct>* out) {
  for (std::size_t l = w.size() - 1; l-- > 0;) {
    if (weights) out->push_back({true, w[l], w[l + 1], rows, true, times});
    if (l > 0) out->push_back({false, rows, w[l], w[l + 1], false, times});
  }
}

}  // namespace

std::vector<UpdateProduct> UpdateProducts(int64_t agents, int64_t obs, int64_t actions,
                                          const std::vector<int64_t>& actor_hidden,
                                          const std::vector<int64_t>& critic_hidden, int64_t rows) {
  const std::vector<int64_t> actor = Widths(obs, actor_hidden, actions);
  const std::vector<int64_t> critic = Widths(agents * (obs + actions), critic_hidden, 1);
  std::vector<UpdateProduct> p;
  Forward(actor, rows, 2 * agents, &p);   // target actor, actor
  Forward(critic, rows, 3 * agents, &p);  // target critic, critic, critic through the actor
  Backward(critic, rows, /*weights=*/true, agents, &p);
  Backward(critic, rows, /*weights=*/false, agents, &p);
  Backward(actor, rows, /*weights=*/true, agents, &p);
  // The actor step adds (mu_i - a_i) W_own onto the critic's first layer, and takes the
  // gradient of those columns back.
  p.push_back({false, rows, critic[1], actions, true, agents});
  p.push_back({false, rows, actions, critic[1], false, agents});
  return p;
}

double ProductFlops(const std::vector<UpdateProduct>& products) {
  double sum = 0;
  for (const UpdateProduct& p : products) {
    sum += 2.0 * static_cast<double>(p.m) * static_cast<double>(p.n) * static_cast<double>(p.k) *
           static_cast<double>(p.count);
  }
  return sum;
}

}  // namespace flotilla::tools
