#!/usr/bin/env python3
"""Independent check of the rough plastic's coat transmittance
T(mu) = 1 - (albedo of the GGX reflection lobe at cos theta = mu), for
alpha = 0.15 and ior 1.5 (the blue sphere of scenes/plastic_spheres.toml),
by a midpoint quadrature of F D G1 G1 / (4 cos_o) over the hemisphere in
numpy, at two resolutions. liar-gpu's table (src/bsdf/plastic.rs) must
give the same values; tests/suite/materials.rs checks it against its own
quadrature of the evaluated lobe.

    python3 scripts/roughplastic_transmittance.py
"""
import numpy as np
a=0.15; eta=1.5
def fresnel(ci, eta):
    # dielectric, from 1 to eta, ci = cos incident (>0)
    s2 = (1-ci*ci)/eta**2
    ct = np.sqrt(np.maximum(0,1-s2))
    rs = (ci - eta*ct)/(ci + eta*ct); rp = (eta*ci - ct)/(eta*ci + ct)
    return np.where(s2>=1, 1.0, 0.5*(rs*rs+rp*rp))
def D(h):
    c2 = h[2]**2; t = (h[0]**2 + h[1]**2)/a**2 + c2
    return 1/(np.pi*a*a*t*t)
def G1(w,h):
    c = w[2]; t2 = (1-c*c)/(c*c)
    g = 2/(1+np.sqrt(1+a*a*t2))
    return np.where((w[0]*h[0]+w[1]*h[1]+w[2]*h[2])/c > 0, g, 0)
def albedo(co, n=4000):
    wo = np.array([np.sqrt(1-co*co),0,co]).reshape(3,1,1)
    # integrate over wi in hemisphere: use mu=cos in (0,1), phi in (0,2pi) midpoint, nonuniform in mu near lobe -> use fine grid
    mu = (np.arange(n)+0.5)/n; phi = (np.arange(2*n)+0.5)/(2*n)*2*np.pi
    M, P = np.meshgrid(mu, phi, indexing='ij')
    s = np.sqrt(1-M*M)
    wi = np.stack([s*np.cos(P), s*np.sin(P), M])
    h = wi + wo; h = h/np.linalg.norm(h,axis=0)
    f = fresnel(np.clip((wo*h).sum(0),0,1), eta)*D(h)*G1(wo,h)*G1(wi,h)/(4*co)
    return f.sum()*(1/n)*(2*np.pi/(2*n))
print("cos_theta  T(1500 steps)  T(3000 steps)")
for c in [1.0, 0.735, 0.51, 0.327, 0.1736, 0.0816]:
    print(f"{c:<10} {1 - albedo(c, 1500):.6f}       {1 - albedo(c, 3000):.6f}")
