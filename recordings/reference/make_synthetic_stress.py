"""Makes synthetic-hs-stress.csv: a SYNTHETIC hot-spot stress history for demonstrating the
fatigue stage of brash until the DEM, coupler and FEM stages exist. It is not a result of the
method and says nothing about any ship.

What it is (all seeded, stdlib only, reproducible):
  * 300 s sampled at 50 Hz (the paper's 5-minute window), four hot spots HS1..HS4;
  * ice impacts arrive as a Poisson process (0.6 per second);
  * each impact's load amplitude is Weibull distributed with the paper's fitted shape k = 3.636
    (scale 98.296, in the paper's load units), and excites a damped 2 Hz local response
    (damping ratio 5 %) at every hot spot with a hot-spot influence factor (MPa per load unit)
    ordered HS1 < HS2 < HS3 < HS4, as the paper's hot spots are ordered by damage;
  * a steady mean stress per hot spot and a little Gaussian noise.

Run:  python3 make_synthetic_stress.py > synthetic-hs-stress.csv
Then: brash import synthetic-hs-stress.csv --output synthetic-hs-stress.mcap --unit MPa
"""
import math
import random

rng = random.Random(20240611)
DT, T = 0.02, 300.0
N = int(round(T / DT))
RATE, K, SCALE = 0.6, 3.636, 98.296
FREQ, ZETA = 2.0, 0.05
# MPa per load unit, HS1..HS4: chosen by hand so that the demo's damage has the order of
# magnitude of the paper's Table 2 (a choice of this synthetic input, not a validation).
INFLUENCE = [0.04, 0.06, 0.09, 0.13]
MEAN = [12.0, 18.0, 25.0, 30.0]  # MPa
NOISE = 0.5  # MPa

impacts = []
t = rng.expovariate(RATE)
while t < T:
    impacts.append((t, rng.weibullvariate(SCALE, K)))
    t += rng.expovariate(RATE)

w = 2 * math.pi * FREQ
wd = w * math.sqrt(1 - ZETA * ZETA)
print("time," + ",".join(f"HS{h + 1}" for h in range(4)))
start = 0
for i in range(N):
    ti = i * DT
    while start < len(impacts) and ti - impacts[start][0] > 6.0:  # responses die out in ~6 s
        start += 1
    r = 0.0
    for t0, a in impacts[start:]:
        if t0 > ti:
            break
        tau = ti - t0
        r += a * math.exp(-ZETA * w * tau) * math.sin(wd * tau)
    row = [MEAN[h] + INFLUENCE[h] * r + rng.gauss(0.0, NOISE) for h in range(4)]
    print(f"{ti:.2f}," + ",".join(f"{v:.4f}" for v in row))
