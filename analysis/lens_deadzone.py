#!/usr/bin/env python3
"""Why an uncorrected lens leaves a rotation error with the model's desired image (docs/targets.md):
R_hat from the lab scene's four vanishing points seen through a radial lens k1 (default -0.2),
at rotations theta about three axes from the desired orientation, estimated as vsrobust does
(the minimal homography, det R_hat = 1, the half-chord of (29) with its clamp at 3 - tr < 0).

  lens_deadzone.py [k1]
"""
import numpy as np
A=np.array([[800,0,320],[0,800,240],[0,0,1.]])
m=np.array([[.2,.2,1],[.2,-.2,1],[-.2,-.2,1],[-.2,.2,1.]])
import sys
k1=float(sys.argv[1]) if len(sys.argv) > 1 else -0.2
def dist(p):
    n=np.linalg.solve(A,p); x,y=n[0]/n[2],n[1]/n[2]; r2=x*x+y*y; f=1+k1*r2
    return A@np.array([f*x,f*y,1])
def H4(src,dst):
    M=[]
    for s,d in zip(src,dst):
        s=s/s[2]; d=d/d[2]
        M.append([*(-s),0,0,0,*(d[0]*s)]); M.append([0,0,0,*(-s),*(d[1]*s)])
    _,_,V=np.linalg.svd(np.array(M)); return V[-1].reshape(3,3)
def rot(w):
    th=np.linalg.norm(w)
    if th==0: return np.eye(3)
    k=w/th; K=np.array([[0,-k[2],k[1]],[k[2],0,-k[0]],[-k[1],k[0],0]])
    return np.eye(3)+np.sin(th)*K+(1-np.cos(th))*K@K
ps=[A@v for v in m]
for th_deg in [0,0.25,0.5,0.75,1.0,1.5]:
  for ax in [(1,1,0),(1,0,0),(0,0,1)]:
    R=rot(np.radians(th_deg)*np.array(ax)/np.linalg.norm(ax))
    seen=[dist(A@(R@v)) for v in m]
    G=np.linalg.inv(A)@H4(ps,seen)@A
    Rh=G/np.cbrt(np.linalg.det(G))
    N=Rh-np.eye(3); tr=np.trace(Rh)
    c2=N[0,0]*N[1,1]-N[0,1]*N[1,0]+N[0,0]*N[2,2]-N[0,2]*N[2,0]+N[1,1]*N[2,2]-N[1,2]*N[2,1]
    chord2 = c2 if abs(c2-(3-tr))<=1e-9 else 3-tr
    print(f"theta {th_deg:5.2f} axis {ax}: 3-tr {3-tr:+.3e} c2N {c2:+.3e} half_chord {0.5*np.sqrt(np.clip(chord2,0,4)):.4e}")
