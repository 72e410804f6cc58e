import sys, numpy as np
import pyvista as pv
from warpsph.io.vtk import read_pvd
for d in sys.argv[1:]:
    m=np.genfromtxt(d+'/metrics.csv',delimiter=',',names=True)
    fr=read_pvd(d+'/run.pvd')
    out=[]
    for t,name in fr[::max(1,len(fr)//5)]+[fr[-1]]:
        g=pv.read(d+'/'+name); w=(g['tag']==0)&(g['phase']==1); r=g['rho'][w]/1000
        out.append('t=%.2f p5 %.3f p95 %.3f' % (t, np.percentile(r,5), np.percentile(r,95)))
    i=len(m)-1
    print(d, 'flux_x', np.round(m['flux_x'],3).tolist(), 'theta_spread end %.3f' % m['theta_spread'][-1])
    print('   ', ' | '.join(out))
