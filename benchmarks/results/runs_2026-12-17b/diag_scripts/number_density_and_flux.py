import numpy as np, sys
from scipy.spatial import cKDTree
def W(q):
    w = np.where(q<3,(3-q)**5,0)-6*np.where(q<2,(2-q)**5,0)+15*np.where(q<1,(1-q)**5,0)
    return w
for r, dx, hf in [(a, float(b), float(c)) for a,b,c in (s.split(':') for s in sys.argv[1:])]:
    d = np.load(r+'/final.npz'); x = d['x']; ph = d['phase']; tag = d['tag']
    h = hf*dx
    # lattice reference
    g = np.arange(-6,7)*dx; X,Y = np.meshgrid(g,g); ref = W(np.hypot(X,Y)/h).sum()
    tr = cKDTree(x); fl = np.where((tag==0))[0]
    inner = fl[(x[fl,0]>3*h)&(x[fl,0]<1-3*h)&(x[fl,1]>3*h)&(x[fl,1]<2-3*h)]
    th = np.array([W(np.linalg.norm(x[tr.query_ball_point(x[i],3*h)]-x[i],axis=1)/h).sum() for i in inner])/ref
    for p in np.unique(ph[inner]):
        s = th[ph[inner]==p]
        print(f"{r} phase {p}: n={s.size} theta mean {s.mean():.4f} min {s.min():.3f} max {s.max():.3f} std {s.std():.4f}")
    # net flux
    print("  fluid mean v:", d['v'][fl].mean(0), " t=", float(d['t']))
