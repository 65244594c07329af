#!/usr/bin/env python3
"""The MADDPG update of pursuit-marl, written in PyTorch: the yardstick for its speed and the
source of its reference values.

    python3 bench/maddpg_torch.py                 # time a 3-agent update (batch 1024) and inference
    python3 bench/maddpg_torch.py --reference crates/pursuit-marl/tests/reference/update.json

The update is the one of crates/pursuit-marl/src/agent.rs (Algorithm 1's inner loop): the
target y = r_i + gamma (1 - done) Q'_i(s', a'), the critic's mean squared TD error, Adam with
gradient-norm clipping, the actor through a straight-through Gumbel-softmax action with a small
logit penalty (against the critic as just updated), then soft target updates. Networks are
stored flat as pursuit-marl's are: per layer W [out, in] row-major, then b [out].

`--reference` builds small networks and a batch from closed-form values (the same formulas are
in crates/pursuit-marl/tests/reference.rs), makes one update of one agent and writes the losses,
the clipped gradients and every parameter afterwards as JSON; it also runs Adam alone on fixed
gradients. Needs `pip install torch numpy`.
"""

import argparse
import json
import math
import statistics
import time

import torch
import torch.nn.functional as F

GAMMA, TAU, LR, CLIP, GUMBEL_TAU, LOGIT_REG = 0.95, 0.01, 1e-2, 0.5, 1.0, 1e-3


def mlp(sizes):
    layers = []
    for i, o in zip(sizes, sizes[1:]):
        layers += [torch.nn.Linear(i, o), torch.nn.ReLU()]
    return torch.nn.Sequential(*layers[:-1])


def flat(net):
    out = []
    for m in net:
        if isinstance(m, torch.nn.Linear):
            out += [m.weight.detach().reshape(-1), m.bias.detach().reshape(-1)]
    return torch.cat(out)


def grads(net):
    out = []
    for m in net:
        if isinstance(m, torch.nn.Linear):
            out += [m.weight.grad.reshape(-1), m.bias.grad.reshape(-1)]
    return torch.cat(out)


def assign(net, values):
    at = 0
    with torch.no_grad():
        for m in net:
            if isinstance(m, torch.nn.Linear):
                for p in (m.weight, m.bias):
                    p.copy_(values[at : at + p.numel()].reshape(p.shape))
                    at += p.numel()
    assert at == values.numel()


class Agent:
    def __init__(self, obs_dim, critic_in, hidden):
        self.actor = mlp([obs_dim, hidden, hidden, 5])
        self.critic = mlp([critic_in, hidden, hidden, 1])
        self.target_actor = mlp([obs_dim, hidden, hidden, 5])
        self.target_critic = mlp([critic_in, hidden, hidden, 1])
        self.target_actor.load_state_dict(self.actor.state_dict())
        self.target_critic.load_state_dict(self.critic.state_dict())
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=LR)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=LR)


def update(agent, i, obs_dim, states, actions, rewards, next_states, next_actions, done, noise):
    """One update of agent i; returns (critic loss, actor loss, clipped critic grad, clipped actor grad)."""
    b = states.shape[0]
    # 1. Target (Eq. 17).
    with torch.no_grad():
        q_next = agent.target_critic(torch.cat([next_states, next_actions], 1)).squeeze(1)
        y = rewards[:, i] + GAMMA * (1 - done) * q_next
    # 2. Critic (Eq. 18).
    q = agent.critic(torch.cat([states, actions], 1)).squeeze(1)
    critic_loss = ((q - y) ** 2).mean()
    agent.critic_opt.zero_grad()
    critic_loss.backward()
    torch.nn.utils.clip_grad_norm_(agent.critic.parameters(), CLIP)
    g_critic = grads(agent.critic).clone()
    agent.critic_opt.step()
    # 3. Actor (Eq. 16), straight-through Gumbel-softmax.
    logits = agent.actor(states[:, i * obs_dim : (i + 1) * obs_dim])
    soft = F.softmax((logits + noise) / GUMBEL_TAU, dim=1)
    hard = F.one_hot(soft.argmax(1), 5).float()
    action = hard - soft.detach() + soft
    a = actions.clone()
    a = torch.cat([a[:, : i * 5], action, a[:, (i + 1) * 5 :]], 1)
    qa = agent.critic(torch.cat([states, a], 1)).squeeze(1)
    actor_loss = -qa.mean() + LOGIT_REG * (logits**2).mean()
    agent.actor_opt.zero_grad()
    actor_loss.backward()
    torch.nn.utils.clip_grad_norm_(agent.actor.parameters(), CLIP)
    g_actor = grads(agent.actor).clone()
    agent.actor_opt.step()
    # 4. Soft target updates (Eq. 19).
    with torch.no_grad():
        for t, s in ((agent.target_actor, agent.actor), (agent.target_critic, agent.critic)):
            for pt, ps in zip(t.parameters(), s.parameters()):
                pt.mul_(1 - TAU).add_(TAU * ps)
    return critic_loss.item(), actor_loss.item(), g_critic, g_actor


def closed_form(n, k, a, b, fn=math.sin):
    return torch.tensor([fn(a * j + b) for j in range(k)], dtype=torch.float32) * n


def one_hot_rows(rows, agents, fn):
    out = torch.zeros(rows, agents * 5)
    for r in range(rows):
        for j in range(agents):
            out[r, j * 5 + fn(r, j)] = 1.0
    return out


def reference(path):
    torch.manual_seed(0)
    n, od, hidden, b, i = 3, 6, 16, 8, 1
    sd = n * od
    ci = sd + 5 * n
    agent = Agent(od, ci, hidden)
    # Networks: parameter k of each = 0.2 sin(0.37 k + phase).
    for net, phase in ((agent.actor, 0.1), (agent.critic, 0.2), (agent.target_actor, 0.3), (agent.target_critic, 0.4)):
        count = flat(net).numel()
        assign(net, closed_form(0.2, count, 0.37, phase))
    states = closed_form(1.0, b * sd, 0.13, 0.5).reshape(b, sd)
    next_states = closed_form(1.0, b * sd, 0.11, 0.0, math.cos).reshape(b, sd)
    actions = one_hot_rows(b, n, lambda r, j: (r + 2 * j) % 5)
    next_actions = one_hot_rows(b, n, lambda r, j: (3 * r + j) % 5)
    rewards = torch.tensor([[((r + j) % 3 - 1) * 0.5 for j in range(n)] for r in range(b)])
    done = torch.tensor([1.0 if r % 4 == 3 else 0.0 for r in range(b)])
    noise = closed_form(0.5, b * 5, 1.7, 0.0).reshape(b, 5)
    cl, al, gc, ga = update(agent, i, od, states, actions, rewards, next_states, next_actions, done, noise)
    # Adam alone: 3 steps on fixed gradients, lr 0.1.
    p = torch.nn.Parameter(torch.tensor([1.0, -2.0, 0.5, 0.0]))
    opt = torch.optim.Adam([p], lr=0.1)
    adam_steps = []
    for g in ([0.3, -4.0, 0.0, 1e-3], [0.25, 2.0, -1.0, 1e-3], [-0.75, 0.5, 2.0, -5.0]):
        p.grad = torch.tensor(g)
        opt.step()
        adam_steps.append(p.detach().tolist())
    out = {
        "torch": torch.__version__,
        "agent": i,
        "critic_loss": cl,
        "actor_loss": al,
        "critic_grad": gc.tolist(),
        "actor_grad": ga.tolist(),
        "actor": flat(agent.actor).tolist(),
        "critic": flat(agent.critic).tolist(),
        "target_actor": flat(agent.target_actor).tolist(),
        "target_critic": flat(agent.target_critic).tolist(),
        "adam": adam_steps,
    }
    with open(path, "w") as f:
        json.dump(out, f, indent=0)
        f.write("\n")
    print(f"wrote {path}: critic loss {cl:.6f}, actor loss {al:.6f}")


def bench(repeats, threads):
    torch.set_num_threads(threads)
    n, od, hidden, b = 3, 6, 128, 1024
    sd = n * od
    agents = [Agent(od, sd + 5 * n, hidden) for _ in range(n)]
    states, next_states = torch.randn(b, sd), torch.randn(b, sd)
    actions = one_hot_rows(b, n, lambda r, j: (r + j) % 5)
    next_actions = one_hot_rows(b, n, lambda r, j: (2 * r + j) % 5)
    rewards, done = torch.randn(b, n), (torch.rand(b) < 0.1).float()
    times = []
    for k in range(repeats + 3):
        t0 = time.perf_counter()
        for i, agent in enumerate(agents):
            noise = -torch.log(-torch.log(torch.rand(b, 5).clamp(1e-10, 1.0)))
            update(agent, i, od, states, actions, rewards, next_states, next_actions, done, noise)
        if k >= 3:
            times.append(time.perf_counter() - t0)
    update_ms = 1e3 * statistics.median(times)
    obs = torch.randn(1, od)
    inf = []
    with torch.no_grad():
        for k in range(2000):
            t0 = time.perf_counter()
            for agent in agents:
                agent.actor(obs).argmax()
            inf.append(time.perf_counter() - t0)
    print(
        f"PyTorch {torch.__version__}, {threads} thread(s): 3-agent update at batch 1024 {update_ms:.1f} ms "
        f"(median of {repeats}); three-actor inference {1e6 * statistics.median(inf):.1f} us"
    )


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reference", metavar="JSON", help="write reference values instead of timing")
    ap.add_argument("--repeats", type=int, default=30)
    args = ap.parse_args()
    if args.reference:
        reference(args.reference)
    else:
        for threads in (1, 2):
            bench(args.repeats, threads)
