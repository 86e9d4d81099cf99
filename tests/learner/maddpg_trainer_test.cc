#include "learner/maddpg_trainer.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "common/experiment.h"
#include "common/rng.h"
#include "learner/compute_threads.h"
#include "learner/networks.h"
#include "policy/policy_runtime.h"

namespace flotilla::learner {
namespace {

TrainerSettings WithSeed(TrainerSettings c, uint64_t seed) {
  c.seed = seed;
  return c;
}

TEST(NetworksTest, SoftUpdateMovesTargetsByTau) {
  StackedMlp source(MlpOptions{2, 3, 2, {4}, true}, 1);
  StackedMlp target(MlpOptions{2, 3, 2, {4}, true}, 2);
  const torch::Tensor before = target->weights[0].clone();
  SoftUpdate(*target, *source, 0.25);
  const torch::Tensor want = 0.25 * source->weights[0] + 0.75 * before;
  EXPECT_TRUE(torch::allclose(target->weights[0], want, 1e-6, 1e-7));
  HardUpdate(*target, *source);
  EXPECT_TRUE(torch::equal(target->biases[1], source->biases[1]));
}

// A module built of stacks, as the shared trainer's networks are.
struct TwoStacksImpl : torch::nn::Module {
  explicit TwoStacksImpl(uint64_t seed)
      : first(register_module("first", StackedMlp(MlpOptions{1, 3, 4, {5}, false, 0}, seed))),
        second(register_module("second", StackedMlp(MlpOptions{1, 4, 2, {}, true, 1}, seed))) {}
  StackedMlp first, second;
};

TEST(NetworksTest, AStackOfOneRunsRowsOfAnyShapeAndModulesOfStacksSaveAndLoad) {
  StackedMlp one(MlpOptions{1, 3, 2, {4}, true}, 5);
  const torch::Tensor x = torch::randn({2, 3, 3});
  const torch::Tensor y = one->Shared(x);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{2, 3, 2}));
  EXPECT_TRUE(torch::allclose(y.reshape({6, 2}), one->forward(x.reshape({6, 3}))[0]));
  // Streams apart: two stacks of one seed start apart.
  TwoStacksImpl a(7), b(8);
  EXPECT_FALSE(torch::equal(a.first->flat.narrow(1, 0, 3), a.second->flat.narrow(1, 0, 3)));
  SoftUpdate(b, a, 0.5);
  HardUpdate(b, a);
  EXPECT_TRUE(torch::equal(b.second->flat, a.second->flat));

  TwoStacksImpl saved(3), loaded(4);
  torch::serialize::OutputArchive out, net;
  saved.save(net);
  out.write("net", net);
  const std::string path = ::testing::TempDir() + "/two_stacks.pt";
  ASSERT_TRUE(SaveArchive(out, path, nullptr).ok());
  torch::serialize::InputArchive in;
  in.load_from(path);
  ASSERT_TRUE(LoadShapeChecked(in, "net", loaded, path).ok());
  EXPECT_TRUE(torch::equal(loaded.first->flat, saved.first->flat));
  EXPECT_TRUE(torch::equal(loaded.second->flat, saved.second->flat));
  // Loaded in place: the parameters are still views of the stack's one array.
  {
    torch::NoGradGuard no_grad;
    loaded.first->flat.add_(1.0);
  }
  EXPECT_TRUE(torch::allclose(loaded.first->weights[0], saved.first->weights[0] + 1.0));
  const Status missing = LoadShapeChecked(in, "other", loaded, path);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("no network 'other'"), std::string::npos) << missing.message();
  std::remove(path.c_str());
}

TEST(NetworksTest, TdTargetBootstrapsThroughTruncationButNotTermination) {
  const torch::Tensor r = torch::tensor({1.0f, 2.0f});
  const torch::Tensor terminal = torch::tensor({0.0f, 1.0f});  // the first was only truncated
  const torch::Tensor next_q = torch::tensor({10.0f, 10.0f});
  const torch::Tensor y = TdTarget(r, terminal, next_q, 0.9);
  EXPECT_FLOAT_EQ(y[0].item<float>(), 1.0f + 0.9f * 10.0f);
  EXPECT_FLOAT_EQ(y[1].item<float>(), 2.0f);
}

TEST(NetworksTest, ActorGradientThroughALinearCriticMatchesTheHandComputedOne) {
  // Critic Q(o, a) = w_o . o + w_a . a + b, actor mu(o) = tanh(W o + c).
  // d(-mean Q)/dW = -(1/B) sum_b (w_a * (1 - mu^2)) o^T.
  torch::manual_seed(2);
  StackedMlp critic(MlpOptions{1, 3 + 2, 1, {}, false}, 3);
  StackedMlp actor(MlpOptions{1, 3, 2, {}, true}, 4);
  const torch::Tensor o = torch::randn({4, 3});
  const torch::Tensor mu = actor->forward(o)[0];  // [4, 2]
  const torch::Tensor loss = -critic->forward(torch::cat({o, mu}, 1)).mean();
  loss.backward();
  // weight0 is [agent][in][out]: the action inputs are rows 3 and 4.
  const torch::Tensor w_a = critic->weights[0].detach()[0].slice(0, 3, 5).squeeze(1);  // [2]
  const torch::Tensor m = mu.detach();
  torch::Tensor want = torch::zeros({2, 3});
  for (int b = 0; b < 4; ++b) {
    for (int j = 0; j < 2; ++j) {
      const float g =
          -w_a[j].item<float>() * (1 - m[b][j].item<float>() * m[b][j].item<float>()) / 4;
      for (int c = 0; c < 3; ++c) want[j][c] += g * o[b][c].item<float>();
    }
  }
  // The actor's weight0 is [agent][in][out], the transpose of W.
  EXPECT_TRUE(torch::allclose(actor->weights[0].grad()[0].t(), want, 1e-5, 1e-6));
  EXPECT_EQ(critic->weights[0].grad().defined(), true);
}

TEST(NetworksTest, GradientsAreClippedPerAgent) {
  std::vector<torch::Tensor> g = {torch::full({2, 3}, 1.0f), torch::full({2, 1}, 1.0f)};
  g[0][1].fill_(0.1f);
  g[1][1].fill_(0.1f);
  ClipGradNormPerAgent(g, 1.0);  // agent 0's norm is 2, agent 1's 0.2
  EXPECT_NEAR(g[0][0][0].item<float>(), 0.5f, 1e-5);
  EXPECT_NEAR(g[1][0][0].item<float>(), 0.5f, 1e-5);
  EXPECT_FLOAT_EQ(g[0][1][0].item<float>(), 0.1f);
}

// The written-out step against torch's: sum the workers' gradients, clip per agent, then
// torch::optim::Adam::step, over several steps (agent 0 clipped, agent 1 not).
TEST(NetworksTest, ClippedAdamStepIsTorchsSumClipAndAdam) {
  torch::manual_seed(3);
  torch::Tensor mine = torch::randn({2, 50}), theirs = mine.clone();
  torch::optim::Adam mine_opt({mine}, torch::optim::AdamOptions(0.01));
  torch::optim::Adam theirs_opt({theirs}, torch::optim::AdamOptions(0.01));
  for (int step = 0; step < 5; ++step) {
    torch::Tensor g0 = torch::randn({2, 50}), g1 = torch::randn({2, 50});
    g0[1].mul_(0.01);
    g1[1].mul_(0.01);
    ClippedAdamStep(mine_opt, mine, {g0.data_ptr<float>(), g1.data_ptr<float>()}, 0.5);
    std::vector<torch::Tensor> sum = {g0 + g1};
    ClipGradNormPerAgent(sum, 0.5);
    theirs.mutable_grad() = sum[0];
    theirs_opt.step();
    ASSERT_TRUE(torch::allclose(mine, theirs, 1e-5, 1e-6)) << "step " << step;
  }
  // The moments are the optimiser's own: a save and load carries them to torch's step.
  std::stringstream saved;
  torch::serialize::OutputArchive out;
  mine_opt.save(out);
  out.save_to(saved);
  torch::serialize::InputArchive in;
  in.load_from(saved);
  torch::Tensor copy = mine.clone();
  torch::optim::Adam copy_opt({copy}, torch::optim::AdamOptions(0.01));
  copy_opt.load(in);
  const torch::Tensor g = torch::randn({2, 50});
  ClippedAdamStep(mine_opt, mine, {g.data_ptr<float>()}, 0.5);
  std::vector<torch::Tensor> clipped = {g.clone()};
  ClipGradNormPerAgent(clipped, 0.5);
  copy.mutable_grad() = clipped[0];
  copy_opt.step();
  EXPECT_TRUE(torch::allclose(mine, copy, 1e-5, 1e-6));
}

// Fills a table with one-step episodes of a bandit: reward -(a - 0.5)^2 per action entry.
void FillBandit(ReplayTable& t, int n, uint64_t seed) {
  Rng rng(seed, 0);
  for (int i = 0; i < n; ++i) {
    float obs[2] = {0.3f, -0.2f}, next[2] = {0.3f, -0.2f};
    const float a = rng.Uniform(-1, 1);
    const float r = -(a - 0.5f) * (a - 0.5f);
    const uint8_t term = 1;
    t.Insert({obs, &a, &r, next, &term, 1, 0, 0});
  }
}

TEST(MaddpgTrainerTest, LearnsTheBestActionOfAOneStepBandit) {
  ConfigureComputeThreads(1);
  const EnvSpec shape{1, 2, 1};
  ReplayTable table(shape, 5000, 1);
  FillBandit(table, 5000, 2);
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 128;
  c.actor_hidden = {16};
  c.critic_hidden = {32, 32};
  c.critic_lr = 3e-3;
  c.actor_lr = 3e-3;
  MaddpgTrainer trainer(WithSeed(c, 3), shape);
  for (int u = 0; u < 1500; ++u) trainer.Update(table, 0);
  const std::vector<float> a = trainer.Act({0.3f, -0.2f}, 1);
  EXPECT_NEAR(a[0], 0.5f, 0.1f);
  EXPECT_EQ(trainer.updates(), 1500);
}

TEST(MaddpgTrainerTest, ReportsPolicyLagOfTheSampledData) {
  const EnvSpec shape{1, 2, 1};
  ReplayTable table(shape, 100, 1);
  FillBandit(table, 100, 2);  // all produced by version 0
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 16;
  MaddpgTrainer trainer(WithSeed(c, 3), shape);
  const UpdateStats s = trainer.Update(table, 7);
  EXPECT_DOUBLE_EQ(s.lag_mean, 7.0);
  EXPECT_EQ(s.lag_max, 7u);
  EXPECT_TRUE(std::isfinite(s.critic_loss));
}

TEST(MaddpgTrainerTest, TheEigenRuntimeActsLikeTheLibTorchActors) {
  const EnvSpec shape{3, 18, 2};
  MaddpgTrainer trainer(WithSeed(DefaultExperiment().learner.trainer, 5), shape);
  Rng rng(9, 0);
  const int n = 33;
  std::vector<float> obs(n * 3 * 18);
  for (float& o : obs) o = rng.Uniform(-3, 3);
  const std::vector<float> want = trainer.Act(obs, n);
  policy::PolicyRuntime runtime(trainer.Policy(), 1, n);
  std::vector<float> got(want.size());
  runtime.Act(obs.data(), n, got.data());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-5) << i;
}

bool SamePolicy(const PolicyParams& a, const PolicyParams& b) {
  if (a.agents.size() != b.agents.size()) return false;
  for (size_t i = 0; i < a.agents.size(); ++i) {
    for (size_t l = 0; l < a.agents[i].size(); ++l) {
      if (a.agents[i][l].weight != b.agents[i][l].weight) return false;
      if (a.agents[i][l].bias != b.agents[i][l].bias) return false;
    }
  }
  return true;
}

TEST(MaddpgTrainerTest, ACheckpointResumesToTheSameNextUpdateBitForBit) {
  ConfigureComputeThreads(1);
  const EnvSpec shape{1, 2, 1};
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 32;
  ReplayTable warm(shape, 500, 1);
  FillBandit(warm, 500, 2);
  MaddpgTrainer a(WithSeed(c, 3), shape);
  for (int u = 0; u < 5; ++u) a.Update(warm, 0);
  char tmpl[] = "/tmp/flotilla_ckpt_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  const std::string path = dir + "/trainer.pt";
  ASSERT_TRUE(a.Save(path).ok());
  MaddpgTrainer b(WithSeed(c, 99), shape);  // other initial weights, replaced by Load
  EXPECT_FALSE(SamePolicy(a.Policy(), b.Policy()));
  ASSERT_TRUE(b.Load(path).ok());
  EXPECT_EQ(b.updates(), 5);
  EXPECT_TRUE(SamePolicy(a.Policy(), b.Policy()));
  // The same next batch for both: identical tables with the same sampling seed.
  ReplayTable ta(shape, 500, 7), tb(shape, 500, 7);
  FillBandit(ta, 500, 8);
  FillBandit(tb, 500, 8);
  const UpdateStats sa = a.Update(ta, 5), sb = b.Update(tb, 5);
  EXPECT_EQ(sa.critic_loss, sb.critic_loss);
  EXPECT_EQ(sa.actor_loss, sb.actor_loss);
  EXPECT_TRUE(SamePolicy(a.Policy(), b.Policy()));  // Adam states came along too
  std::system(("rm -rf '" + dir + "'").c_str());
}

TEST(MaddpgTrainerTest, ACorruptOrMismatchedCheckpointIsRefusedAndNothingIsHalfLoaded) {
  const EnvSpec shape{1, 2, 1};
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 16;
  char tmpl[] = "/tmp/flotilla_ckpt_XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  MaddpgTrainer t(WithSeed(c, 3), shape);
  const PolicyParams before = t.Policy();
  const std::string garbage = dir + "/garbage.pt";
  FILE* f = std::fopen(garbage.c_str(), "wb");
  std::fputs("not a checkpoint", f);
  std::fclose(f);
  const Status s = t.Load(garbage);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(garbage), std::string::npos);
  EXPECT_FALSE(t.Load(dir + "/missing.pt").ok());
  TrainerSettings wider = c;
  wider.actor_hidden = {32, 32};
  MaddpgTrainer other(WithSeed(wider, 4), shape);
  ASSERT_TRUE(other.Save(dir + "/wider.pt").ok());
  EXPECT_FALSE(t.Load(dir + "/wider.pt").ok());
  EXPECT_TRUE(SamePolicy(before, t.Policy()));
  EXPECT_EQ(t.updates(), 0);
  std::system(("rm -rf '" + dir + "'").c_str());
}

// A table of K agents whose agent 0 sees and does exactly what the single agent of a
// one-agent table does (the others get other data).
void FillAgents(ReplayTable& t, int agents, int n, uint64_t seed) {
  Rng own(seed, 0), others(seed, 1);
  for (int i = 0; i < n; ++i) {
    std::vector<float> o(agents * 4), a(agents * 2), r(agents), next(agents * 4);
    std::vector<uint8_t> d(agents, 0);
    for (int k = 0; k < agents; ++k) {
      Rng& rng = k == 0 ? own : others;
      for (int j = 0; j < 4; ++j) o[k * 4 + j] = rng.Uniform(-1, 1);
      for (int j = 0; j < 4; ++j) next[k * 4 + j] = rng.Uniform(-1, 1);
      for (int j = 0; j < 2; ++j) a[k * 2 + j] = rng.Uniform(-1, 1);
      r[k] = rng.Uniform(-1, 0);
      d[k] = rng.Uniform() < 0.2f;
    }
    t.Insert({o.data(), a.data(), r.data(), next.data(), d.data(), 1, 0, 0});
  }
}

TEST(MaddpgTrainerTest, StackedDdpgAgentsLearnExactlyAsTheyWouldAlone) {
  ConfigureComputeThreads(1);
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.centralised = false;
  c.batch_size = 64;
  c.actor_hidden = {16, 16};
  ReplayTable alone_table({1, 4, 2}, 300, 5), fleet_table({3, 4, 2}, 300, 5);
  FillAgents(alone_table, 1, 300, 6);
  FillAgents(fleet_table, 3, 300, 6);
  MaddpgTrainer alone(WithSeed(c, 8), {1, 4, 2}), fleet(WithSeed(c, 8), {3, 4, 2});
  for (int u = 0; u < 10; ++u) {
    alone.Update(alone_table, 0);
    fleet.Update(fleet_table, 0);
  }
  const std::vector<DenseLayer> a = alone.Policy().agents[0], b = fleet.Policy().agents[0];
  for (size_t l = 0; l < a.size(); ++l) {
    for (size_t i = 0; i < a[l].weight.size(); ++i) {
      ASSERT_NEAR(a[l].weight[i], b[l].weight[i], 1e-6) << "layer " << l << " weight " << i;
    }
  }
}

// MADDPG's update written with torch autograd, as the paper states it, for the trainer's
// hand-written passes to match: critics regress on r + gamma (1 - terminal) Q'(s', mu'(s')),
// then actor i ascends Q_i with its own action from mu_i and the others' as sampled.
struct ReferenceMaddpg {
  ReferenceMaddpg(const TrainerSettings& c, const EnvSpec& s)
      : config(c),
        shape(s),
        actor_opts{s.num_agents, s.obs_dim, s.action_dim, c.actor_hidden, true},
        critic_opts{s.num_agents, s.num_agents * (s.obs_dim + s.action_dim), 1, c.critic_hidden,
                    false},
        actors(actor_opts, c.seed),
        target_actors(actor_opts, c.seed),
        critics(critic_opts, ~c.seed),
        target_critics(critic_opts, ~c.seed),
        actor_opt(actors->parameters(), torch::optim::AdamOptions(c.actor_lr)),
        critic_opt(critics->parameters(), torch::optim::AdamOptions(c.critic_lr)) {}

  void Step(const torch::Tensor& loss, StackedMlp& net, torch::optim::Adam& opt) {
    std::vector<torch::Tensor> params = net->parameters();
    std::vector<torch::Tensor> g = torch::autograd::grad({loss}, params);
    ClipGradNormPerAgent(g, config.grad_clip);
    for (size_t p = 0; p < params.size(); ++p) params[p].mutable_grad() = g[p];
    opt.step();
  }

  void Update(ReplayTable& table) {
    const int64_t b = config.batch_size, k = shape.num_agents;
    const torch::Tensor o = torch::empty({b, k, shape.obs_dim}), next = torch::empty_like(o);
    const torch::Tensor a = torch::empty({b, k, shape.action_dim});
    const torch::Tensor r = torch::empty({b, k}), term = torch::empty({b, k});
    std::vector<uint64_t> versions(static_cast<size_t>(b));
    table.Sample(static_cast<int>(b),
                 {o.data_ptr<float>(), a.data_ptr<float>(), r.data_ptr<float>(),
                  next.data_ptr<float>(), term.data_ptr<float>(), versions.data(), nullptr});
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor next_a = target_actors->forward(next.transpose(0, 1));  // [K, b, act]
      const torch::Tensor next_q =
          target_critics
              ->forward(torch::cat({next.flatten(1), next_a.transpose(0, 1).flatten(1)}, 1))
              .squeeze(2);
      y = TdTarget(r.t(), term.t(), next_q, config.gamma);
    }
    const torch::Tensor q =
        critics->forward(torch::cat({o.flatten(1), a.flatten(1)}, 1)).squeeze(2);
    Step((q - y).pow(2).sum() / static_cast<double>(b), critics, critic_opt);

    const torch::Tensor mu = actors->forward(o.transpose(0, 1));  // [K, b, act]
    const torch::Tensor eye = torch::eye(k).view({k, 1, k, 1});
    const torch::Tensor joint = a.unsqueeze(0) * (1 - eye) + mu.unsqueeze(2) * eye;
    const torch::Tensor in = torch::cat(
        {o.flatten(1).unsqueeze(0).expand({k, b, k * shape.obs_dim}), joint.flatten(2)}, 2);
    const torch::Tensor q_pi = critics->forward(in).squeeze(2);
    const double n = static_cast<double>(b);
    Step(-q_pi.sum() / n + config.action_l2 * mu.pow(2).sum() / (n * shape.action_dim), actors,
         actor_opt);
    SoftUpdate(*target_actors, *actors, config.tau);
    SoftUpdate(*target_critics, *critics, config.tau);
  }

  TrainerSettings config;
  EnvSpec shape;
  MlpOptions actor_opts, critic_opts;
  StackedMlp actors, target_actors, critics, target_critics;
  torch::optim::Adam actor_opt, critic_opt;
};

TEST(MaddpgTrainerTest, TheUpdateIsMaddpgsAsWrittenWithAutograd) {
  ConfigureComputeThreads(1);
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 48;
  c.actor_hidden = {16, 16};
  c.critic_hidden = {24, 12};
  c.threads = 2;
  const EnvSpec shape{3, 4, 2};
  ReplayTable t1(shape, 300, 5), t2(shape, 300, 5);
  FillAgents(t1, 3, 300, 6);
  FillAgents(t2, 3, 300, 6);
  MaddpgTrainer trainer(WithSeed(c, 8), shape);
  ReferenceMaddpg reference(WithSeed(c, 8), shape);
  for (int u = 0; u < 4; ++u) {
    trainer.Update(t1, 0);
    reference.Update(t2);
  }
  const PolicyParams got = trainer.Policy(), want = ActorsAsPolicy(reference.actors, shape);
  for (size_t k = 0; k < 3; ++k) {
    for (size_t l = 0; l < got.agents[k].size(); ++l) {
      for (size_t i = 0; i < got.agents[k][l].weight.size(); ++i) {
        ASSERT_NEAR(got.agents[k][l].weight[i], want.agents[k][l].weight[i], 1e-5)
            << "agent " << k << " layer " << l << " weight " << i;
      }
    }
  }
}

TEST(MaddpgTrainerTest, TwoWorkersSplittingTheBatchMakeTheSameUpdateAsOne) {
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.batch_size = 96;
  c.actor_hidden = {16, 16};
  ReplayTable t1({3, 4, 2}, 300, 5), t2({3, 4, 2}, 300, 5);
  FillAgents(t1, 3, 300, 6);
  FillAgents(t2, 3, 300, 6);
  MaddpgTrainer one(WithSeed(c, 8), {3, 4, 2});
  c.threads = 2;
  MaddpgTrainer two(WithSeed(c, 8), {3, 4, 2});
  for (int u = 0; u < 5; ++u) {
    const UpdateStats s1 = one.Update(t1, 0), s2 = two.Update(t2, 0);
    EXPECT_NEAR(s1.critic_loss, s2.critic_loss, 1e-5 * std::abs(s1.critic_loss));
  }
  const PolicyParams p1 = one.Policy(), p2 = two.Policy();
  for (size_t k = 0; k < 3; ++k) {
    for (size_t l = 0; l < p1.agents[k].size(); ++l) {
      for (size_t i = 0; i < p1.agents[k][l].weight.size(); ++i) {
        ASSERT_NEAR(p1.agents[k][l].weight[i], p2.agents[k][l].weight[i], 1e-5)
            << "agent " << k << " layer " << l;
      }
    }
  }
}

// Agent 0's update after one step on two tables that differ only in agent 1's observations
// and actions: identical for independent DDPG critics (each sees its own agent only),
// different for MADDPG's centralised ones (which see every agent).
std::vector<float> AgentZeroActorAfterOneUpdate(bool centralised, float agent1_value) {
  const EnvSpec shape{2, 4, 2};
  ReplayTable table(shape, 64, 1);
  Rng rng(3, 0);
  for (int i = 0; i < 64; ++i) {
    std::vector<float> o(2 * 4), n(2 * 4), a(2 * 2), r(2);
    for (float& x : o) x = rng.Uniform(-1, 1);
    for (float& x : n) x = rng.Uniform(-1, 1);
    for (float& x : a) x = rng.Uniform(-1, 1);
    for (float& x : r) x = rng.Uniform(-1, 0);
    for (int d = 0; d < 4; ++d) o[4 + d] = n[4 + d] = agent1_value * (d + 1);
    for (int d = 0; d < 2; ++d) a[2 + d] = agent1_value;
    std::vector<uint8_t> term(2, 0);
    table.Insert({o.data(), a.data(), r.data(), n.data(), term.data(), 1, 0, 0});
  }
  TrainerSettings c = DefaultExperiment().learner.trainer;
  c.centralised = centralised;
  c.batch_size = 16;
  c.seed = 1;
  MaddpgTrainer trainer(c, shape);
  trainer.Update(table, 0);
  trainer.Update(table, 0);  // the second actor step goes through an updated critic
  return trainer.Policy().agents[0][0].weight;
}

TEST(MaddpgTrainerTest, DdpgCriticsSeeOnlyTheirOwnAgent) {
  EXPECT_EQ(AgentZeroActorAfterOneUpdate(/*centralised=*/false, 0.5f),
            AgentZeroActorAfterOneUpdate(/*centralised=*/false, -0.7f));
  EXPECT_NE(AgentZeroActorAfterOneUpdate(/*centralised=*/true, 0.5f),
            AgentZeroActorAfterOneUpdate(/*centralised=*/true, -0.7f));
}

}  // namespace
}  // namespace flotilla::learner
