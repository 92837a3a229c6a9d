"""Write the example catalogue of `tbi screen` (deterministic): bridges.csv, 30 simply
supported spans of 8-40 m between the frequency bounds of EN 1991-2 Fig. 6.10, and
trains.csv, 20 generated formations (conventional coaches and articulated sets)."""

def lower(l):
    return 80.0 / l if l <= 20.0 else 23.58 * l ** -0.592

def upper(l):
    return 94.76 * l ** -0.748

def zeta(l):
    # EN 1991-2 Table 6.6, prestressed concrete / reinforced concrete lower limits [%]
    return (1.0 + 0.07 * (20.0 - l)) / 100.0 if l < 20.0 else 0.01

rows = []
for i in range(30):
    l = 8.0 + 32.0 * i / 29.0
    # the frequency from the lower bound to 90 % of the way to the upper, in a fixed pattern
    s = ((i * 7) % 10) / 10.0
    f = lower(l) + 0.9 * s * (upper(l) - lower(l))
    m = 8000.0 + 17000.0 * (((i * 3) % 11) / 10.0)
    rows.append((f"B{i + 1:02d}", round(l, 3), round(m, 1), round(f, 4), round(zeta(l), 5)))
with open("bridges.csv", "w") as fh:
    fh.write("id,span_m,mass_per_length_kg_m,first_frequency_hz,damping_ratio\n")
    for r in rows:
        fh.write(",".join(str(x) for x in r) + "\n")

with open("trains.csv", "w") as fh:
    fh.write("formation,position_m,load_n\n")
    for k in range(20):
        name = f"F{k + 1:02d}"
        axles = []
        if k % 2 == 0:
            # conventional: a power car, then coaches of length D with bogies 2.5 m wheelbase
            coach = 18.0 + 1.0 * (k // 2)
            n = 8 + (k // 2) % 5
            load = 150e3 + 5e3 * (k % 7)
            x = 0.0
            for a in (0.0, 3.0, 14.0, 17.0):
                axles.append((x + a, 195e3))
            x = 20.0 + 3.0
            for c in range(n):
                for a in (0.0, 2.5, coach - 5.0, coach - 2.5):
                    axles.append((x + a, load))
                x += coach
        else:
            # articulated: sets of length D on shared two-axle bogies (3 m wheelbase)
            d = 17.0 + 0.6 * (k // 2)
            n = 10 + (k // 2) % 4
            load = 170e3 + 4e3 * (k % 5)
            for b in range(n + 1):
                axles.append((b * d, load))
                axles.append((b * d + 3.0, load))
        for x, p in axles:
            fh.write(f"{name},{x:.3f},{p:.1f}\n")
