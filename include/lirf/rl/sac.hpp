#pragma once
// Soft Actor-Critic (Haarnoja et al. 2018, with automatic entropy tuning), following SB3's
// update order and defaults. One update:
//   1. a~, log pi(a~|s) from the actor (reparameterised)
//   2. alpha:  J(log a) = -log a * (log pi + H_target)         (alpha used below is pre-step)
//   3. critic: y = r + gamma (1 - d) (min_k Q'_k(s', a') - alpha log pi(a'|s')),  a' ~ pi(s')
//              J(Q_k) = 1/2 mean (Q_k(s, a) - y)^2
//   4. actor:  J(pi) = mean(alpha log pi(a~|s) - min_k Q_k(s, a~))   (with the updated critics)
//   5. Polyak: Q'_k <- (1 - tau) Q'_k + tau Q_k
// Terminal transitions do not bootstrap; time-limit truncations do (the loop stores them as
// non-terminal). All buffers are allocated at construction or on the first update.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "lirf/core/concepts.hpp"
#include "lirf/core/error.hpp"
#include "lirf/core/fields.hpp"
#include "lirf/core/lanes.hpp"
#include "lirf/core/memory.hpp"
#include "lirf/nn/adam.hpp"
#include "lirf/nn/mlp.hpp"
#include "lirf/rl/exploration_noise.hpp"
#include "lirf/rl/replay_buffer.hpp"
#include "lirf/rl/squashed_gaussian.hpp"

namespace lirf {

// The SAC settings, and the parameters of the exploration noise the agent collects with
// (rl/exploration_noise.hpp): NoiseConfig is its Noise's Config. SacConfig, white noise's, is the
// paper's and every bundled programme's.
template <AgentConfig NoiseConfig = WhiteNoiseConfig>
struct BasicSacConfig {
  double actor_lr = 3e-4;
  double critic_lr = 3e-4;
  double alpha_lr = 3e-4;
  int batch_size = 256;
  double gamma = 0.99;
  double tau = 0.005;
  long buffer_size = 1'000'000;
  long learning_starts = 100;  // uniform-random actions before this many steps, no updates
  int train_freq = 1;          // env steps between update rounds
  int gradient_steps = 1;      // updates per round
  double init_alpha = 1.0;
  bool auto_alpha = true;
  double target_entropy = std::numeric_limits<double>::quiet_NaN();  // NaN: -|A|
  double log_std_min = -20, log_std_max = 2;
  NoiseConfig noise;  // collect_action's exploration noise; the updates are unaffected
  // 1: every update on the calling thread. 2: the twin critics' passes (and the actor's two
  // forward passes) run side by side on a second thread; the results are bit-identical to 1.
  int threads = 1;

  // Throws lirf::Error naming the first field out of range, with its value. Sizes are checked
  // for the smallest transition (1-D observations and actions) here, and for the real one by
  // validate(obs_dim, act_dim), which Sac calls.
  void validate() const { validate(1, 1); }
  // The replay buffer holds buffer_size transitions (o, a, r, o', terminal) of
  // (2 obs_dim + act_dim + 2) floats each, allocated whole at construction: their bytes must fit
  // in the machine's physical memory (lirf/core/memory.hpp). batch_size is at most
  // max_batch_size: an update keeps every layer's activations and gradients per sample (about
  // 25 KB a sample for the paper's 3 x 128 networks, so 2^20 samples already need ~25 GB), and
  // its sampled transitions must fit in memory as well.
  void validate(int obs_dim, int act_dim) const {
    const char* w = "SacConfig";
    auto lr_ok = [](double v) { return std::isfinite(v) && v > 0 && v < 1; };
    require(lr_ok(actor_lr), w, "actor_lr must be finite and in (0, 1)", actor_lr);
    require(lr_ok(critic_lr), w, "critic_lr must be finite and in (0, 1)", critic_lr);
    require(lr_ok(alpha_lr), w, "alpha_lr must be finite and in (0, 1)", alpha_lr);
    require(batch_size > 0, w, "batch_size must be positive", batch_size);
    if (batch_size > max_batch_size)
      throw Error(w, "batch_size must be at most " + to_text(max_batch_size), to_text(batch_size));
    require(std::isfinite(gamma) && gamma >= 0 && gamma <= 1, w, "gamma must be in [0, 1]", gamma);
    require(std::isfinite(tau) && tau > 0 && tau <= 1, w, "tau must be in (0, 1]", tau);
    require(buffer_size > 0, w, "buffer_size must be positive", buffer_size);
    if (obs_dim < 1 || act_dim < 1)
      throw Error(w, "validate: dimensions must be positive", to_text(obs_dim) + " and " + to_text(act_dim));
    const auto transition = (2 * std::uint64_t(obs_dim) + std::uint64_t(act_dim) + 2) * sizeof(Scalar);
    require_fits_in_memory(static_cast<std::uint64_t>(buffer_size), transition, w, "buffer_size");
    require_fits_in_memory(static_cast<std::uint64_t>(batch_size), transition, w, "batch_size");
    require(learning_starts >= 0, w, "learning_starts must be >= 0", learning_starts);
    require(train_freq > 0, w, "train_freq must be positive", train_freq);
    require(gradient_steps >= 0, w, "gradient_steps must be >= 0", gradient_steps);
    require(std::isfinite(init_alpha) && init_alpha > 0, w, "init_alpha must be finite and > 0", init_alpha);
    require(std::isnan(target_entropy) || std::isfinite(target_entropy), w,
            "target_entropy must be finite (or NaN for -|A|)", target_entropy);
    require(std::isfinite(log_std_min) && std::isfinite(log_std_max) && log_std_min < log_std_max, w,
            "log_std_min must be < log_std_max", log_std_min);
    noise.validate();
    require(threads == 1 || threads == 2, w, "threads must be 1 or 2", threads);
  }
  static constexpr int max_batch_size = 1 << 20;

  // The same SAC settings with another exploration noise's parameters, e.g. for a Sac with
  // Ar1Noise: cfg.with_noise(Ar1NoiseConfig{.beta = 0.9}).
  template <AgentConfig Other>
  BasicSacConfig<Other> with_noise(Other other) const {
    static_assert(field_count<BasicSacConfig>() == 17, "SacConfig has another field: copy it in with_noise");
    return {actor_lr, critic_lr, alpha_lr, batch_size, gamma, tau, buffer_size, learning_starts,
            train_freq, gradient_steps, init_alpha, auto_alpha, target_entropy, log_std_min,
            log_std_max, std::move(other), threads};
  }

  // Every field, for the record a checkpoint keeps of the configuration (lirf/core/fields.hpp).
  template <class V>
  void visit_fields(V&& v) const {
    static_assert(field_count<BasicSacConfig>() == 17, "SacConfig has another field: add it to visit_fields");
    v("actor_lr", actor_lr);
    v("critic_lr", critic_lr);
    v("alpha_lr", alpha_lr);
    v("batch_size", batch_size);
    v("gamma", gamma);
    v("tau", tau);
    v("buffer_size", buffer_size);
    v("learning_starts", learning_starts);
    v("train_freq", train_freq);
    v("gradient_steps", gradient_steps);
    v("init_alpha", init_alpha);
    v("auto_alpha", auto_alpha);
    v("target_entropy", target_entropy);
    v("log_std_min", log_std_min);
    v("log_std_max", log_std_max);
    v("noise", noise);
    v("threads", threads, same_results);
  }
};

using SacConfig = BasicSacConfig<>;

struct SacStats {
  std::int64_t updates = 0;
  Scalar critic_loss = 0, actor_loss = 0, alpha = 0, entropy = 0;  // of the last update
};

// The paper's networks: 3 x 128 ReLU for the actor (mean and log sigma) and each critic.
template <int ObsDim, int ActDim> using DefaultSacActor = Mlp<ObsDim, 128, 128, 128, 2 * ActDim>;
template <int ObsDim, int ActDim> using DefaultSacCritic = Mlp<ObsDim + ActDim, 128, 128, 128, 1>;

// Noise: the exploration noise collect_action draws (rl/exploration_noise.hpp), built from
// Config::noise and restarted by begin_episode(); WhiteNoise is SAC's.
template <int ObsDim, int ActDim, Network Actor = DefaultSacActor<ObsDim, ActDim>,
          Network Critic = DefaultSacCritic<ObsDim, ActDim>, class Noise = WhiteNoise<ActDim>>
  requires(Actor::in_dim == ObsDim && Actor::out_dim == 2 * ActDim &&
           Critic::in_dim == ObsDim + ActDim && Critic::out_dim == 1) && ExplorationNoise<Noise, ActDim>
class Sac {
 public:
  using Config = BasicSacConfig<typename Noise::Config>;  // SacConfig for WhiteNoise
  using Observation = Vec<ObsDim>;
  using Action = Vec<ActDim>;
  using ActorNet = Actor;
  using CriticNet = Critic;
  using NoiseType = Noise;
  static constexpr int obs_dim = ObsDim, act_dim = ActDim;

  Sac(const Config& cfg, Rng& rng)
      : cfg_((cfg.validate(ObsDim, ActDim), cfg)), replay_(cfg.buffer_size), noise_(cfg_.noise) {
    actor_.init(rng);
    for (auto& q : q_) q.init(rng);
    for (int k = 0; k < 2; ++k) q_target_[k].params() = q_[k].params();
    actor_opt_ = Adam(Actor::num_params, {.lr = cfg_.actor_lr});
    for (auto& o : q_opt_) o = Adam(Critic::num_params, {.lr = cfg_.critic_lr});
    log_alpha_ = Vector::Constant(1, static_cast<Scalar>(std::log(cfg_.init_alpha)));
    alpha_opt_ = Adam(1, {.lr = cfg_.alpha_lr});
    target_entropy_ = std::isnan(cfg_.target_entropy) ? Scalar(-ActDim) : Scalar(cfg_.target_entropy);
    dist_.log_std_min = static_cast<Scalar>(cfg_.log_std_min);
    dist_.log_std_max = static_cast<Scalar>(cfg_.log_std_max);
    next_dist_.log_std_min = act_dist_.log_std_min = dist_.log_std_min;
    next_dist_.log_std_max = act_dist_.log_std_max = dist_.log_std_max;
    act_in_.resize(ObsDim, 1);
    actor_grad_ = Vector::Zero(Actor::num_params);
    for (auto& g : q_grad_) g = Vector::Zero(Critic::num_params);
    alpha_grad_ = Vector::Zero(1);
    for (auto& r : route_) r.resize(static_cast<std::size_t>(cfg_.batch_size));
  }

  // The policy: a sample from pi(.|o), or its mode when deterministic.
  Action act(const Observation& o, Rng& rng, bool deterministic) {
    act_in_.col(0) = o;
    const Matrix& head = actor_.forward(act_in_, act_cache_);
    Action a;
    if (deterministic) {
      SquashedGaussian<ActDim>::mode(head, a);
    } else {
      act_dist_.sample(head, rng);
      a = act_dist_.action().col(0);
    }
    return finite(a, "Sac::act");
  }

  // What to do while collecting data: uniform-random before learning_starts, else a sample of
  // pi(.|o) with the exploration noise's next draw. WhiteNoise draws what act() draws, in the
  // same order: collecting with it is sampling with act().
  Action collect_action(const Observation& o, Rng& rng) {
    if (steps_ < cfg_.learning_starts) {
      Action a;
      for (int i = 0; i < ActDim; ++i) a[i] = static_cast<Scalar>(rng.uniform(-1.0, 1.0));
      return a;
    }
    const auto& eps = noise_.next(rng);
    act_in_.col(0) = o;
    act_dist_.sample_with(actor_.forward(act_in_, act_cache_), eps);
    return finite(act_dist_.action().col(0), "Sac::collect_action");
  }

  // The training loop calls this before each episode: the exploration noise starts afresh.
  void begin_episode() { noise_.reset(); }

  // Stores a transition. `terminal` only for absorbing states, never for time limits. Every
  // value must be one the policy could act on: finite observations, actions in [-1, 1] (the
  // tanh-squashed range; float tanh reaches +-1 exactly), a finite reward.
  void observe(const Observation& o, const Action& a, Scalar r, const Observation& o2, bool terminal) {
    if (!std::isfinite(r))
      throw Error("Sac::observe", "non-finite reward at step " + to_text(steps_), to_text(r));
    // The values as "1 nan 0"; built only on the way to an error.
    auto values = [](const auto& v) {
      return to_text(v.transpose().format(Eigen::IOFormat(Eigen::StreamPrecision, Eigen::DontAlignCols, " ", " ")));
    };
    if (!o.allFinite())
      throw Error("Sac::observe", "non-finite observation at step " + to_text(steps_), values(o));
    if (!o2.allFinite())
      throw Error("Sac::observe", "non-finite next observation at step " + to_text(steps_), values(o2));
    if (!(a.array().abs() <= Scalar(1)).all())  // NaN fails <= as well
      throw Error("Sac::observe", "action outside [-1, 1] at step " + to_text(steps_), values(a));
    replay_.add(o, a, r, o2, terminal);
    ++steps_;
  }

  // Called once per environment step: runs the configured updates when due.
  void train_step(Rng& rng) {
    // As SB3: updates begin once more than learning_starts transitions are stored.
    if (steps_ <= cfg_.learning_starts || steps_ % cfg_.train_freq != 0) return;
    for (int k = 0; k < cfg_.gradient_steps; ++k) update(rng);
  }

  // One gradient update on a batch drawn from the replay buffer.
  void update(Rng& rng) {
    const Eigen::Index b = cfg_.batch_size;
    replay_.sample(b, rng, batch_);
    const Scalar inv_b = Scalar(1) / static_cast<Scalar>(b);

    // Both lanes' noise is drawn here, in the serial order, so that threads = 2 gives the same
    // numbers as threads = 1.
    dist_.draw(b, rng);
    next_dist_.draw(b, rng);

    // 1. a~ ~ pi(.|s), reparameterised and kept for the actor step; a' ~ pi(.|s') for step 3.
    both([&] { dist_.apply(actor_.forward(batch_.obs, actor_cache_)); },
         [&] { next_dist_.apply(actor_.forward(batch_.next_obs, actor_cache_next_)); });

    // 2. Temperature, with alpha taken before its own step (as SB3).
    const Scalar alpha = std::exp(log_alpha_[0]);
    if (cfg_.auto_alpha) {
      alpha_grad_[0] = -(dist_.log_prob().array() + target_entropy_).mean();
      alpha_opt_.step(log_alpha_, alpha_grad_);
    }

    // 3. Critics against the soft Bellman target, one critic per lane.
    stack(batch_.next_obs, next_dist_.action(), critic_in_next_);
    const Matrix* qt[2] = {nullptr, nullptr};
    both([&] { qt[0] = &q_target_[0].forward(critic_in_next_, q_target_cache_[0]); },
         [&] { qt[1] = &q_target_[1].forward(critic_in_next_, q_target_cache_[1]); });
    const Matrix& qt1 = *qt[0];
    const Matrix& qt2 = *qt[1];
    target_.resize(1, b);
    target_.array() = batch_.reward.array() +
                      static_cast<Scalar>(cfg_.gamma) * (1 - batch_.terminal.array()) *
                          (qt1.array().min(qt2.array()) - alpha * next_dist_.log_prob().array());
    stack(batch_.obs, batch_.action, critic_in_);
    Scalar lane_loss[2] = {0, 0};
    auto fit_critic = [&](int k) {
      const Matrix& q = q_[k].forward(critic_in_, q_cache_[k]);
      dq_lane_[k].resize(1, b);
      dq_lane_[k].array() = (q.array() - target_.array()) * inv_b;  // d/dQ of 1/2 mean (Q - y)^2
      lane_loss[k] = Scalar(0.5) * (q.array() - target_.array()).square().mean();
      q_grad_[k].setZero();
      q_[k].backward(critic_in_, q_cache_[k], dq_lane_[k], &q_grad_[k], nullptr);
      q_opt_[k].step(q_[k].params(), q_grad_[k]);
    };
    both([&] { fit_critic(0); }, [&] { fit_critic(1); });
    const Scalar critic_loss = lane_loss[0] + lane_loss[1];
    if (!std::isfinite(critic_loss))
      throw Error("Sac::update", "non-finite critic loss at update " + to_text(stats_.updates + 1),
                  to_text(critic_loss));

    // 4. Actor: ascend min_k Q_k(s, a~) - alpha log pi, gradient through a~ only.
    stack(batch_.obs, dist_.action(), critic_in_);
    const Matrix* qp[2] = {nullptr, nullptr};
    both([&] { qp[0] = &q_[0].forward(critic_in_, q_cache_[0]); }, [&] { qp[1] = &q_[1].forward(critic_in_, q_cache_[1]); });
    const Matrix& qp1 = *qp[0];
    const Matrix& qp2 = *qp[1];
    const Scalar actor_loss =
        (alpha * dist_.log_prob().array() - qp1.array().min(qp2.array())).mean();
    if (!std::isfinite(actor_loss))
      throw Error("Sac::update", "non-finite actor loss at update " + to_text(stats_.updates + 1),
                  to_text(actor_loss));
    // The min routes each sample's gradient to one critic (the first on ties); only dQ/da~ is
    // needed, not the critics' weight gradients.
    d_action_.resize(ActDim, b);
    if constexpr (requires { &Critic::template backward_columns<ActDim>; }) {
      // Backward through each critic on just the samples it decides: one batch's worth in all.
      Eigen::Index n[2] = {0, 0};
      for (Eigen::Index j = 0; j < b; ++j) {
        const int k = qp1(0, j) <= qp2(0, j) ? 0 : 1;
        route_[k][static_cast<std::size_t>(n[k]++)] = static_cast<int>(j);
      }
      dq_.setConstant(1, b, -inv_b);
      // Each lane writes only the columns its critic decides.
      auto route_back = [&](int k) {
        if (n[k] > 0)
          q_[k].template backward_columns<ActDim>(critic_in_, q_cache_[k], dq_, route_[k].data(), n[k], sub_cache_[k],
                                                  d_action_);
      };
      both([&] { route_back(0); }, [&] { route_back(1); });
    } else {
      dq_.resize(1, b);
      dq_.array() = -(qp1.array() <= qp2.array()).template cast<Scalar>() * inv_b;
      q_[0].backward(critic_in_, q_cache_[0], dq_, nullptr, &d_critic_in_[0]);
      dq_.array() = -(qp1.array() > qp2.array()).template cast<Scalar>() * inv_b;
      q_[1].backward(critic_in_, q_cache_[1], dq_, nullptr, &d_critic_in_[1]);
      d_action_ = d_critic_in_[0].bottomRows(ActDim) + d_critic_in_[1].bottomRows(ActDim);
    }
    d_log_prob_.resize(1, b);
    d_log_prob_.setConstant(alpha * inv_b);
    dist_.backward(d_action_, d_log_prob_, d_head_);
    actor_grad_.setZero();
    // The actor's backward has no twin to pair with, so with two threads each of its layers is
    // split by rows between the lanes (the same sums either way).
    auto halves = [this](auto&& f0, auto&& f1) { both(f0, f1); };
    if constexpr (requires { actor_.backward(batch_.obs, actor_cache_, d_head_, &actor_grad_, nullptr, halves); })
      actor_.backward(batch_.obs, actor_cache_, d_head_, &actor_grad_, nullptr, halves);
    else
      actor_.backward(batch_.obs, actor_cache_, d_head_, &actor_grad_, nullptr);
    actor_opt_.step(actor_.params(), actor_grad_, halves);

    // 5. Targets trail the critics, one per lane.
    const auto tau = static_cast<Scalar>(cfg_.tau);
    both([&] { polyak_update(q_target_[0].params(), q_[0].params(), tau); },
         [&] { polyak_update(q_target_[1].params(), q_[1].params(), tau); });

    ++stats_.updates;
    stats_.critic_loss = critic_loss;
    stats_.actor_loss = actor_loss;
    stats_.alpha = alpha;
    stats_.entropy = -dist_.log_prob().mean();
  }

  const Config& config() const { return cfg_; }
  const SacStats& stats() const { return stats_; }
  long steps() const { return steps_; }
  Scalar alpha() const { return std::exp(log_alpha_[0]); }
  const Actor& actor() const { return actor_; }
  Actor& actor() { return actor_; }
  const Critic& critic(int k) const { return q_[k]; }
  const Critic& target_critic(int k) const { return q_target_[k]; }
  const ReplayBuffer<ObsDim, ActDim>& replay() const { return replay_; }
  ReplayBuffer<ObsDim, ActDim>& replay() { return replay_; }

  // Every learned number, for checkpoints and determinism checks.
  template <class Visitor> void visit_state(Visitor&& v) {
    v("actor", actor_.params());
    v("q0", q_[0].params()); v("q1", q_[1].params());
    v("q0_target", q_target_[0].params()); v("q1_target", q_target_[1].params());
    v("log_alpha", log_alpha_);
  }
  template <class Visitor> void visit_optimisers(Visitor&& v) {
    v("actor", actor_opt_); v("q0", q_opt_[0]); v("q1", q_opt_[1]); v("log_alpha", alpha_opt_);
  }

 private:
  Action finite(const Action& a, const char* where) const {
    if (!a.allFinite())
      throw Error(where, "non-finite action after " + to_text(stats_.updates) + " updates", to_text(a.transpose()));
    return a;
  }

  // Runs f0 and f1, side by side when cfg_.threads == 2 (they must touch disjoint state).
  template <class F0, class F1> void both(F0&& f0, F1&& f1) {
    if (cfg_.threads == 2) {
      lanes_.run(f0, f1);
    } else {
      f0();
      f1();
    }
  }

  static void stack(const Matrix& top, const Matrix& bottom, Matrix& out) {
    out.resize(ObsDim + ActDim, top.cols());
    out.topRows(ObsDim) = top;
    out.bottomRows(ActDim) = bottom;
  }

  Config cfg_;
  Actor actor_;
  Critic q_[2], q_target_[2];
  Adam actor_opt_, q_opt_[2], alpha_opt_;
  Vector log_alpha_;
  Scalar target_entropy_ = 0;
  ReplayBuffer<ObsDim, ActDim> replay_;
  long steps_ = 0;
  SacStats stats_;
  Noise noise_;  // collect_action's

  // Scratch, reused across updates.
  TransitionBatch<ObsDim, ActDim> batch_;
  typename Actor::Cache actor_cache_, actor_cache_next_, act_cache_;
  typename Critic::Cache q_cache_[2], q_target_cache_[2], sub_cache_[2];
  SquashedGaussian<ActDim> dist_, next_dist_, act_dist_;
  std::vector<int> route_[2];  // batch columns whose min is critic k
  Matrix act_in_, critic_in_, critic_in_next_, target_, dq_, dq_lane_[2], d_critic_in_[2], d_action_, d_log_prob_,
      d_head_;
  TwoLanes lanes_;
  Vector actor_grad_, q_grad_[2], alpha_grad_;
};

// Sac with the paper's networks, exploring with Noise: SacWithNoise<12, 2, Ar1Noise>.
template <int ObsDim, int ActDim, template <int> class Noise>
using SacWithNoise = Sac<ObsDim, ActDim, DefaultSacActor<ObsDim, ActDim>, DefaultSacCritic<ObsDim, ActDim>, Noise<ActDim>>;

}  // namespace lirf
