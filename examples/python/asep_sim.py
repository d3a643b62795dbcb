#!/usr/bin/env python3
"""A small ASEP ring simulator written outside asep-oracle (standard library only).

It implements the update rules of asep-oracle's DESIGN.md section 2.3 from their
definitions, independently of the crate's reference lattice, and prints one CSV row per
independent replica (`replica,seed,steps,hops,flow`), ready for

    python3 asep_sim.py --model parallel --L 20 --N 6 --p 0.75 --steps 4000 --replicas 20 \\
        > flows.csv
    asep-oracle certify --model parallel --L 20 --N 6 --p 0.75 --input flows.csv

`--bug NAME` switches on one of the classic mistakes, which certification must reject:
  one-minus-p       hop with probability 1 - p instead of p
  no-wrap           the hop from cell L-1 to cell 0 is never made
  in-place          "parallel" update done in place, cell by cell (particles move twice)
  short-sweep       random-sequential with L-1 elementary updates per step
  cluster-off-by-one  backward-ordered: the walk back through a cluster stops one
                    particle early (a cluster's last particle never moves)
  biased-coin       the coin is 1% too likely to say hop (relative)

Each replica starts from a uniformly random configuration and runs `--burn-in` steps
(default 10 L^1.5, the KPZ relaxation time scale) before counting. Replica r is seeded
with `seed * 1000003 + r` in Python's Mersenne Twister.
"""
import argparse
import random
import sys

BUGS = ["one-minus-p", "no-wrap", "in-place", "short-sweep", "cluster-off-by-one", "biased-coin"]


class Ring:
    def __init__(self, L, N, p, bug, rng):
        self.L, self.N, self.bug, self.rng = L, N, bug, rng
        self.p = {"one-minus-p": 1 - p, "biased-coin": min(1.0, p * 1.01)}.get(bug, p)
        cells = [1] * N + [0] * (L - N)
        rng.shuffle(cells)
        self.occ = cells

    def coin(self):
        return self.p >= 1.0 or self.rng.random() < self.p

    def ahead(self, i):
        return (i + 1) % self.L

    def can_hop(self, i):
        """Particle at i may hop into i+1 (not across the seam with the no-wrap bug)."""
        if self.bug == "no-wrap" and i == self.L - 1:
            return False
        return self.occ[i] == 1 and self.occ[self.ahead(i)] == 0

    def hop(self, i):
        self.occ[i], self.occ[self.ahead(i)] = 0, 1

    # --- one time step per rule; each returns the hops made -------------------------
    def random_sequential(self):
        hops = 0
        for _ in range(self.L - 1 if self.bug == "short-sweep" else self.L):
            i = self.rng.randrange(self.L)
            if self.can_hop(i) and self.coin():
                self.hop(i)
                hops += 1
        return hops

    def parallel(self):
        if self.bug == "in-place":
            hops = 0
            for i in range(self.L):
                if self.can_hop(i) and self.coin():
                    self.hop(i)
                    hops += 1
            return hops
        movers = [i for i in range(self.L) if self.can_hop(i) and self.coin()]
        for i in movers:
            self.hop(i)
        return len(movers)

    def rule_184(self):
        self.p = 1.0
        return self.parallel()

    def backward_ordered(self):
        L, occ = self.L, self.occ
        new = occ[:]
        hops = 0
        # A cluster front is a particle with an empty cell ahead at the start of the step.
        for front in (i for i in range(L) if self.can_hop(i)):
            length = 1
            while length < L and occ[(front - length) % L] == 1:
                length += 1
            # Front first, then each particle behind only if the one ahead just hopped.
            # The off-by-one bug stops one particle early: a cluster's last never moves.
            last = length - 1 if self.bug == "cluster-off-by-one" and length > 1 else length
            for k in range(last):
                if not self.coin():
                    break
                i = (front - k) % L
                new[i], new[self.ahead(i)] = 0, 1
                hops += 1
        self.occ = new
        return hops

    def forward_ordered(self):
        L, occ = self.L, self.occ
        positions = [i for i in range(L) if occ[i] == 1]
        if not positions or len(positions) == L:
            return 0
        new = [0] * L
        hops = 0
        for k, i in enumerate(positions):
            nxt = positions[(k + 1) % len(positions)]
            gap = (nxt - i - 1) % L
            if self.bug == "no-wrap" and i + gap >= L:
                gap = L - 1 - i
            g = 0
            while g < gap and self.coin():
                g += 1
            new[(i + g) % L] = 1
            hops += g
        self.occ = new
        return hops

    def sublattice_parallel(self):
        hops = 0
        for start in (0, 1):
            movers = [i for i in range(start, self.L, 2) if self.can_hop(i) and self.coin()]
            for i in movers:
                self.hop(i)
            hops += len(movers)
        return hops

    def backward_sweep(self, s=0):
        hops = 0
        for k in range(self.L):
            i = (s - k) % self.L
            if self.can_hop(i) and self.coin():
                self.hop(i)
                hops += 1
        return hops

    def forward_sweep(self, s=0):
        hops = 0
        for k in range(self.L):
            i = (s + k) % self.L
            if self.can_hop(i) and self.coin():
                self.hop(i)
                hops += 1
        return hops

    def shuffled(self):
        order = [i for i in range(self.L) if self.occ[i] == 1]
        self.rng.shuffle(order)
        hops = 0
        for i in order:  # particles are labelled by their cell at the start of the step
            if self.can_hop(i) and self.coin():
                self.hop(i)
                hops += 1
        return hops


RULES = {
    "random-sequential": Ring.random_sequential,
    "parallel": Ring.parallel,
    "rule-184": Ring.rule_184,
    "backward-ordered": Ring.backward_ordered,
    "forward-ordered": Ring.forward_ordered,
    "sublattice-parallel": Ring.sublattice_parallel,
    "backward-sweep": Ring.backward_sweep,
    "forward-sweep": Ring.forward_sweep,
    "shuffled": Ring.shuffled,
}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", required=True, choices=sorted(RULES))
    ap.add_argument("--L", type=int, required=True)
    ap.add_argument("--N", type=int, required=True)
    ap.add_argument("--p", type=float, default=1.0)
    ap.add_argument("--steps", type=int, required=True)
    ap.add_argument("--replicas", type=int, required=True)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--burn-in", type=int, default=None)
    ap.add_argument("--bug", choices=BUGS, default=None)
    a = ap.parse_args()
    burn = a.burn_in if a.burn_in is not None else int(10 * a.L ** 1.5)
    step = RULES[a.model]
    out = sys.stdout
    out.write("replica,seed,steps,hops,flow\n")
    for r in range(a.replicas):
        seed = a.seed * 1000003 + r
        ring = Ring(a.L, a.N, a.p, a.bug, random.Random(seed))
        for _ in range(burn):
            step(ring)
        hops = sum(step(ring) for _ in range(a.steps))
        out.write(f"{r},{seed},{a.steps},{hops},{hops / (a.L * a.steps)!r}\n")


if __name__ == "__main__":
    main()
