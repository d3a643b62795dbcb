# Run: python3 docs/references/stats_references.py (mpmath 1.3, about 30 s); prints the
# reference values of the unit tests of src/certify/stats.rs other than the power integral
# (that one: docs/references/noncentral_t_power.py, whose over_u this file reuses).
#  - t quantiles t_{nu, 1 - a/2} (Student's t survival function as the regularized
#    incomplete beta, solved by findroot), against which t_critical is tested on both
#    sides of its switch to the Cornish-Fisher expansion (A&S 26.7.5) at nu = 1e4; with
#    the expansion's error and its next term (3 z^7 + 19 z^5 + 17 z^3 - 15 z) / (384 nu^3);
#  - the noncentrality delta with P(|T'| > c) = 0.9 (findroot on over_u), for
#    detectable_bias;
#  - the variance test's d, p-value and detectable ratios (chi-square by the regularized
#    incomplete gamma, quantiles by 300 bisections);
#  - the Brown-Forsythe p-value of two fixed samples (median, absolute deviations, pooled
#    t with n_a + n_b - 2 df), by hand in 40 digits.
import os
from mpmath import mp, mpf, betainc, findroot, sqrt, erfinv, nstr, gammainc, inf
src = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), 'noncentral_t_power.py')).read()
exec(src.split('for nu, delta, c in')[0])
mp.dps = 40

def t_sf(t, nu):
    nu, t = mpf(nu), mpf(t)
    return betainc(nu/2, mpf(1)/2, 0, nu/(nu + t*t), regularized=True)/2

def t_quantile(nu, a):
    a = mpf(a)
    return findroot(lambda t: t_sf(t, nu) - a/2, sqrt(2)*erfinv(1 - a))

print('t_critical: nu, a, t_{nu,1-a/2}, expansion - exact, next term')
for nu in [10000, 10001, 20000, 100000]:
    for a in ['0.05', '1e-6', '1e-8']:
        q = t_quantile(nu, a)
        z = sqrt(2)*erfinv(1 - mpf(a)); n = mpf(nu)
        cf = z + (z**3 + z)/(4*n) + (5*z**5 + 16*z**3 + 3*z)/(96*n*n)
        nxt = (3*z**7 + 19*z**5 + 17*z**3 - 15*z)/(384*n**3)
        print(' ', nu, a, nstr(q, 20), nstr(cf - q, 3), nstr(nxt, 3))

print('noncentrality for power 0.9: nu, a, c, delta')
mp.dps = 20
for nu, a in [(9, '1e-6'), (19, '1e-3')]:
    c = t_quantile(nu, a)
    d = findroot(lambda d: over_u(nu, d, c) - mpf('0.9'), c + 2)
    print(' ', nu, a, nstr(c, 18), nstr(d, 18))
mp.dps = 40

def chi_cdf(x, d): return gammainc(mpf(d)/2, 0, mpf(x)/2, regularized=True)
def chi_sf(x, d): return gammainc(mpf(d)/2, mpf(x)/2, inf, regularized=True)
def chi_q(p, d):
    p = mpf(p); lo, hi = mpf(0), mpf(d)*10 + 100
    for _ in range(300):
        mid = (lo + hi)/2
        if (chi_cdf(mid, d) < p) if p < 0.5 else (chi_sf(mid, d) > 1 - p): lo = mid
        else: hi = mid
    return (lo + hi)/2

print('variance_test: n, s2, sigma2, kappa, a, d, p, detectable ratios')
for (n, s2, sigma2, kappa, a) in [(21, 2.0, 1.0, 0.0, 1e-6), (21, 0.5, 1.0, 0.5, 1e-6), (40, 1.3, 1.0, -0.4, 1e-3)]:
    nf = mpf(n)
    d = 2/(2/(nf - 1) + mpf(kappa)/nf)
    x = d*mpf(s2)/mpf(sigma2)
    p = 2*min(chi_cdf(x, d), chi_sf(x, d))
    lo = chi_q(mpf(a)/2, d)/chi_q(mpf('0.9'), d)
    hi = chi_q(1 - mpf(a)/2, d)/chi_q(mpf('0.1'), d)
    print(' ', n, s2, sigma2, kappa, a, nstr(d, 20), nstr(p, 20), nstr(lo, 20), nstr(hi, 20))

def median(x):
    v = sorted(x); n = len(v)
    return v[n//2] if n % 2 else (v[n//2 - 1] + v[n//2])/2

def brown_forsythe(a, b):
    a = [mpf(x) for x in a]; b = [mpf(x) for x in b]
    da = [abs(x - median(a)) for x in a]; db = [abs(x - median(b)) for x in b]
    na, nb = len(da), len(db)
    ma, mb = sum(da)/na, sum(db)/nb
    va = sum((x - ma)**2 for x in da)/(na - 1); vb = sum((x - mb)**2 for x in db)/(nb - 1)
    pooled = ((na - 1)*va + (nb - 1)*vb)/(na + nb - 2)
    t = (ma - mb)/sqrt(pooled*(mpf(1)/na + mpf(1)/nb))
    return t, 2*t_sf(abs(t), na + nb - 2)

print('brown_forsythe: samples, t, p')
# The samples of the test: a (11 values) and b (14) exact in binary, c (12) as the
# f64 values the test computes.
a = [0.5 + ((7*i) % 11 - 5)/128 for i in range(11)]
b = [0.5 + ((5*i) % 14 - 6.5)/64 for i in range(14)]
c = [0.5 + ((3*i) % 12 - 5.5)/100 for i in range(12)]
for name, x, y in [('a b', a, b), ('b a', b, a), ('a c', a, c)]:
    t, p = brown_forsythe(x, y)
    print(' ', name, nstr(t, 20), nstr(p, 20))
