import sys, numpy as np
import pyvista as pv
from warpsph.io.vtk import read_pvd
for d in sys.argv[1:]:
    fr=read_pvd(d+'/run.pvd'); out=[]
    for t,name in fr:
        g=pv.read(d+'/'+name); f=g['tag']==0
        ph=g['phase'][f]; rho=g['rho'][f]
        rho0=np.array([100.,1000.])[ph]
        vr=[ (1/rho[ph==k]).sum()/(1/rho0[ph==k]).sum()-1 for k in (0,1)]
        out.append('%.1f:%+.3f/%+.3f' % (t, vr[0], vr[1]))
    print(d, ' '.join(out))
