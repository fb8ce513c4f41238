#!/usr/bin/env python3
"""Writes <map>.scen for the shipped MovingAI maps: random start/goal pairs on free cells, seeded,
with the octile optimal length (no corner cutting, MovingAI convention; -1 when unreachable)."""
import heapq, math, random, sys, glob, os

def load(path):
    lines = open(path).read().split('\n')
    h = int(lines[1].split()[1]); w = int(lines[2].split()[1])
    grid = [lines[4 + y][:w] for y in range(h)]
    return w, h, [[c in '.GS' for c in row] for row in grid]

def octile(w, h, free, s, g):
    dist = {s: 0.0}; pq = [(0.0, s)]
    while pq:
        d, (x, y) = heapq.heappop(pq)
        if (x, y) == g: return d
        if d > dist[(x, y)]: continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                if not dx and not dy: continue
                nx, ny = x + dx, y + dy
                if not (0 <= nx < w and 0 <= ny < h) or not free[ny][nx]: continue
                if dx and dy and not (free[y][nx] and free[ny][x]): continue
                nd = d + (math.sqrt(2) if dx and dy else 1.0)
                if nd < dist.get((nx, ny), 1e18):
                    dist[(nx, ny)] = nd; heapq.heappush(pq, (nd, (nx, ny)))
    return -1.0

def clearance_ok(w, h, free, x, y):
    return all(0 <= x + dx < w and 0 <= y + dy < h and free[y + dy][x + dx]
               for dx in (-1, 0, 1) for dy in (-1, 0, 1))

for path in sorted(glob.glob(os.path.join(os.path.dirname(os.path.abspath(__file__)), '*.map'))):
    w, h, free = load(path)
    rnd = random.Random(os.path.basename(path))
    cells = [(x, y) for y in range(h) for x in range(w) if clearance_ok(w, h, free, x, y)]
    out = ['version 1']
    solvable = not os.path.basename(path).startswith('unsolvable')
    n = 0; tries = 0
    while n < 6 and tries < 5000:
        tries += 1
        s = rnd.choice(cells); g = rnd.choice(cells)
        if math.dist(s, g) < 0.5 * max(w, h): continue
        L = octile(w, h, free, s, g)
        if (L >= 0) != solvable: continue
        out.append('%d\t%s\t%d\t%d\t%d\t%d\t%d\t%d\t%.8f' % (0, os.path.basename(path), w, h, s[0], s[1], g[0], g[1], L))
        n += 1
    open(path[:-4] + '.scen', 'w').write('\n'.join(out) + '\n')
    print(path, n)
