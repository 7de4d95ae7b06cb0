import icropt

wrench = open("examples/wrench.wkt").read()
sites = icropt.top_icrs(wrench, 3, half_angle_deg=20, max_width=100, certify=False)
for k, site in enumerate(sites, start=1):
    a, b = site.regions
    print(f"{k}: value {site.value:.6g}, edges {a.edges} {b.edges}, avoids {len(site.excluded)}")

comb = icropt.optimal_icr(open("examples/comb.wkt").read(), finger_radius=6, certify=False)
print([(u.ring, round(u.start, 9), round(u.length, 9)) for u in comb.unreachable])
print(comb.value == icropt.optimal_icr(open("examples/comb.wkt").read(), certify=False).value)
