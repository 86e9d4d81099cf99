#include "common/policy_structure.h"

#include <cmath>

namespace flotilla {
namespace {

DenseLayer Shape(uint32_t kind, uint32_t rows, uint32_t cols, uint32_t offset = 0,
                 uint32_t count = 0) {
  DenseLayer d;
  d.kind = kind;
  d.rows = rows;
  d.cols = cols;
  d.offset = offset;
  d.count = count;
  return d;
}

std::string Where(size_t l) { return "layer " + std::to_string(l) + ": "; }

}  // namespace

std::vector<DenseLayer> LayerShapes(const PolicyShape& shape) {
  std::vector<DenseLayer> out;
  uint32_t in = static_cast<uint32_t>(shape.env.obs_dim);
  if (shape.attention > 0) {
    const uint32_t h = shape.attention;
    out.push_back(Shape(DenseLayer::kSelf, h, shape.entities.self_dim));
    for (const EntityLayout::Group& g : shape.entities.groups) {
      out.push_back(Shape(DenseLayer::kEntities, h, g.width, g.offset, g.count));
      out.push_back(Shape(DenseLayer::kQuery, h, h));
    }
    in = h * static_cast<uint32_t>(1 + shape.entities.groups.size());
  }
  for (size_t l = 0; l <= shape.hidden.size(); ++l) {
    const uint32_t o =
        l < shape.hidden.size() ? shape.hidden[l] : static_cast<uint32_t>(shape.env.action_dim);
    out.push_back(Shape(DenseLayer::kDense, o, in));
    in = o;
  }
  return out;
}

std::string LayerProblem(const std::vector<DenseLayer>& layers, uint32_t obs_dim,
                         uint32_t action_dim) {
  if (layers.empty()) return "no layers";
  for (size_t l = 0; l < layers.size(); ++l) {
    const DenseLayer& d = layers[l];
    if (d.kind > DenseLayer::kQuery) return Where(l) + "unknown kind " + std::to_string(d.kind);
    if (d.rows == 0 || d.cols == 0) return Where(l) + "no inputs or no outputs";
    if (d.weight.size() != static_cast<size_t>(d.rows) * d.cols || d.bias.size() != d.rows) {
      return Where(l) + std::to_string(d.weight.size()) + " weights and " +
             std::to_string(d.bias.size()) + " biases for " + std::to_string(d.rows) + "x" +
             std::to_string(d.cols);
    }
    for (const std::vector<float>* values : {&d.weight, &d.bias}) {
      for (float v : *values) {
        if (!std::isfinite(v)) return Where(l) + "non-finite weight or bias";
      }
    }
  }
  size_t l = 0;
  uint32_t in = obs_dim;
  if (IsSetNetwork(layers)) {
    const DenseLayer& self = layers[0];
    if (uint64_t{self.offset} + self.cols > obs_dim) {
      return Where(0) + "own features past the observation's " + std::to_string(obs_dim);
    }
    in = self.rows;
    for (l = 1; l < layers.size() && layers[l].kind == DenseLayer::kEntities; l += 2) {
      const DenseLayer& e = layers[l];
      if (e.count == 0 || uint64_t{e.offset} + uint64_t{e.count} * e.cols > obs_dim) {
        return Where(l) + "entities past the observation's " + std::to_string(obs_dim);
      }
      if (l + 1 >= layers.size() || layers[l + 1].kind != DenseLayer::kQuery ||
          layers[l + 1].cols != self.rows || layers[l + 1].rows != e.rows) {
        return Where(l + 1) + "expected the query of the entities before it (" +
               std::to_string(e.rows) + "x" + std::to_string(self.rows) + ")";
      }
      in += e.rows;
    }
  }
  if (l >= layers.size()) return "no dense layers after the set encoder";
  for (; l < layers.size(); ++l) {
    const DenseLayer& d = layers[l];
    if (d.kind != DenseLayer::kDense) return Where(l) + "a set layer among the dense ones";
    if (d.cols != in) {
      return Where(l) + std::to_string(d.cols) + " inputs, expected " + std::to_string(in);
    }
    in = d.rows;
  }
  if (in != action_dim) {
    return "the last layer gives " + std::to_string(in) + " outputs, expected " +
           std::to_string(action_dim) + " actions";
  }
  return "";
}

}  // namespace flotilla
