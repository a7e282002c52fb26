/*
 * MPC Studio sample emulator: a three-zone office building like LBNL71T (MPCPy paper).
 *
 * FMI 2.0 for Model Exchange and Co-Simulation in one binary. Physics and parameters are
 * documented in ../EMULATOR.md. Value references and parameter defaults come from
 * emulator_vars.h, generated together with modelDescription.xml by generate.py.
 *
 * Zones: 0 = wes (west office), 1 = hal (core hall), 2 = eas (east office); each has a
 * resistance heater and a cooling heat pump (COP from the outdoor temperature).
 * States per zone (15): air, exterior wall (4 nodes, outside first), roof (3, outside first),
 * floor slab (5, top first), furniture, air humidity ratio. Then two partitions of 2 nodes
 * (office side first): west-hall and east-hall.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "emulator_vars.h"

#define SIGMA 5.670374419e-8 /* Stefan-Boltzmann [W/(m2.K4)] */
#define RHO_AIR 1.2          /* [kg/m3] */
#define CP_AIR 1006.0        /* [J/(kg.K)] */
#define H_FG 2.45e6          /* latent heat of vaporisation [J/kg] */
#define P_ATM 101325.0       /* [Pa] */
#define DEG (3.14159265358979323846 / 180.0)
#define NZ 3
#define ZONE_STATES 15
#define PAR_OFFSET (NZ * ZONE_STATES)
#define MAX_NODES 6
#define YEAR_S (365.0 * 86400.0)

typedef struct {
    int n;
    double C[MAX_NODES];     /* heat capacity per node [J/(m2.K)] */
    double K[MAX_NODES - 1]; /* conductance between node i and i+1 [W/(m2.K)] */
    double Ka;               /* side a surface to node 0 [W/(m2.K)] */
    double Kb;               /* node n-1 to side b surface [W/(m2.K)] */
    double Rhalf[MAX_NODES];
} Wall;

typedef struct {
    fmi2CallbackFunctions cb;
    char name[128];
    int isCS;
    int initialized;
    double time;
    double p[NP];
    double u[NU];
    double x[NX];
    Wall wal, roo, sla, par;
    double AFlo[NZ], AWin[NZ], AOpq[NZ], AParZ[NZ], ARad[NZ], V[NZ];
} Model;

/* ---------------------------------------------------------------- construction */

static void wall_add(Wall *w, double d, double k, double rho, double c, int nodes) {
    for (int i = 0; i < nodes && w->n < MAX_NODES; i++) {
        double ds = d / nodes;
        w->C[w->n] = rho * c * ds;
        w->Rhalf[w->n] = ds / (2.0 * k);
        w->n++;
    }
}

static void wall_finish(Wall *w) {
    for (int i = 0; i + 1 < w->n; i++) w->K[i] = 1.0 / (w->Rhalf[i] + w->Rhalf[i + 1]);
    w->Ka = 1.0 / w->Rhalf[0];
    w->Kb = 1.0 / w->Rhalf[w->n - 1];
}

static void build(Model *m) {
    const double *p = m->p;
    memset(&m->wal, 0, sizeof(Wall));
    memset(&m->roo, 0, sizeof(Wall));
    memset(&m->sla, 0, sizeof(Wall));
    memset(&m->par, 0, sizeof(Wall));
    /* exterior wall, outside -> inside: brick, insulation, concrete */
    wall_add(&m->wal, 0.10, 0.89, 1920.0, 790.0, 1);
    wall_add(&m->wal, p[P_dInsWal], p[P_kIns], 30.0, 1400.0, 1);
    wall_add(&m->wal, 0.15, 1.4, 2240.0, 900.0, 2);
    wall_finish(&m->wal);
    /* roof, outside -> inside: insulation, concrete deck */
    wall_add(&m->roo, p[P_dInsRoo], p[P_kIns], 30.0, 1400.0, 1);
    wall_add(&m->roo, 0.18, 1.4, 2240.0, 900.0, 2);
    wall_finish(&m->roo);
    /* slab, top -> ground: concrete, insulation, 1 m of soil */
    wall_add(&m->sla, 0.15, 1.4, 2240.0, 900.0, 2);
    wall_add(&m->sla, p[P_dInsSla], p[P_kIns], 30.0, 1400.0, 1);
    wall_add(&m->sla, 1.0, 1.3, 1500.0, 1600.0, 2);
    wall_finish(&m->sla);
    /* partition: 12 cm masonry block */
    wall_add(&m->par, 0.12, 0.7, 1400.0, 1000.0, 2);
    wall_finish(&m->par);

    m->AFlo[0] = p[P_AFlo_wes];
    m->AFlo[1] = p[P_AFlo_hal];
    m->AFlo[2] = p[P_AFlo_eas];
    m->AWin[0] = p[P_AWin_wes];
    m->AWin[1] = 0.0;
    m->AWin[2] = p[P_AWin_eas];
    double AWal[NZ] = {p[P_AWal_wes], p[P_AWal_hal], p[P_AWal_eas]};
    m->AParZ[0] = p[P_APar];
    m->AParZ[1] = 2.0 * p[P_APar];
    m->AParZ[2] = p[P_APar];
    for (int z = 0; z < NZ; z++) {
        m->AOpq[z] = fmax(AWal[z] - m->AWin[z], 0.0);
        m->V[z] = m->AFlo[z] * p[P_hRoo];
        /* interior surfaces that absorb radiant gains: walls, ceiling, floor, partitions, furniture */
        m->ARad[z] = m->AOpq[z] + 3.0 * m->AFlo[z] + m->AParZ[z];
    }
}

/* ---------------------------------------------------------------- physics helpers */

static double sat_pressure(double T) { /* Magnus formula over water [Pa] */
    double tc = T - 273.15;
    return 611.2 * exp(17.62 * tc / (243.12 + tc));
}

static double humidity_ratio(double T, double phi) {
    double pw = fmin(fmax(phi, 0.0), 1.0) * sat_pressure(T);
    return 0.622 * pw / (P_ATM - pw);
}

typedef struct {
    double cosZen; /* cosine of the zenith angle */
    double azi;    /* solar azimuth from south, west positive [rad] */
    double I0;     /* extraterrestrial normal irradiance [W/m2] */
} Sun;

/* Solar position (Spencer 1971) from FMU time = seconds since 1 Jan 00:00 local standard time. */
static Sun sun_position(const Model *m, double t) {
    Sun s;
    double tm = fmod(t, YEAR_S);
    if (tm < 0) tm += YEAR_S;
    double day = tm / 86400.0; /* days since 1 Jan 00:00 */
    double B = 2.0 * 3.14159265358979323846 * floor(day) / 365.0;
    double dec = 0.006918 - 0.399912 * cos(B) + 0.070257 * sin(B) - 0.006758 * cos(2 * B) +
                 0.000907 * sin(2 * B) - 0.002697 * cos(3 * B) + 0.00148 * sin(3 * B);
    double eot = 229.18 * (0.000075 + 0.001868 * cos(B) - 0.032077 * sin(B) -
                           0.014615 * cos(2 * B) - 0.04089 * sin(2 * B)); /* [min] */
    double clock_h = (day - floor(day)) * 24.0;
    double tz_h = m->p[P_timZon] / 3600.0;
    double solar_h = clock_h + (4.0 * (m->p[P_lon] - 15.0 * tz_h) + eot) / 60.0;
    double omega = (solar_h - 12.0) * 15.0 * DEG;
    double phi = m->p[P_lat] * DEG;
    s.cosZen = sin(phi) * sin(dec) + cos(phi) * cos(dec) * cos(omega);
    s.azi = atan2(cos(dec) * sin(omega), cos(dec) * cos(omega) * sin(phi) - sin(dec) * cos(phi));
    s.I0 = 1367.0 * (1.0 + 0.033 * cos(B));
    return s;
}

typedef struct {
    double cosInc; /* cosine of the incidence angle on the surface */
    double beam;   /* beam + circumsolar diffuse [W/m2] */
    double diff;   /* isotropic sky diffuse + ground reflected [W/m2] */
} Facade;

/* Irradiance on a vertical facade of azimuth gam (south 0, west +pi/2), Hay-Davies sky. */
static Facade facade(const Model *m, const Sun *s, double gam) {
    Facade f;
    double dni = fmax(m->u[U_weaHDirNor], 0.0), dhi = fmax(m->u[U_weaHDifHor], 0.0);
    double ghi = fmax(m->u[U_weaHGloHor], 0.0);
    f.cosInc = 0.0;
    f.beam = 0.0;
    double Ai = 0.0;
    if (s->cosZen > 0.0) {
        double sinZen = sqrt(fmax(1.0 - s->cosZen * s->cosZen, 0.0));
        f.cosInc = sinZen * cos(s->azi - gam);
        Ai = fmin(fmax(dni / s->I0, 0.0), 1.0);
        double Rb = fmax(f.cosInc, 0.0) / fmax(s->cosZen, 0.0872);
        f.beam = dni * fmax(f.cosInc, 0.0) + dhi * Ai * Rb;
    }
    f.diff = dhi * (1.0 - Ai) * 0.5 + ghi * m->p[P_rhoGro] * 0.5;
    return f;
}

static double incidence_modifier(double cosInc) { /* ASHRAE form, b0 = 0.1 */
    if (cosInc <= 0.0) return 0.0;
    return fmax(1.0 - 0.1 * (1.0 / cosInc - 1.0), 0.0);
}

/* Conduction inside a wall; qa, qb: flux into node 0 and node n-1 from the surfaces [W/m2]. */
static void wall_rhs(const Wall *w, const double *T, double qa, double qb, double *dT) {
    for (int i = 0; i < w->n; i++) {
        double q = 0.0;
        if (i == 0) q += qa;
        if (i == w->n - 1) q += qb;
        if (i > 0) q += w->K[i - 1] * (T[i - 1] - T[i]);
        if (i + 1 < w->n) q += w->K[i] * (T[i + 1] - T[i]);
        dT[i] = q / w->C[i];
    }
}

/* Massless interior surface between a node (conductance K) and zone air (coefficient h) that
   absorbs a radiant flux q [W/m2]. Returns the flux into the node; *toAir gets the flux to air. */
static double inner_surface(double Tn, double K, double Ta, double h, double q, double *toAir) {
    double Ts = (h * Ta + K * Tn + q) / (h + K);
    *toAir = h * (Ts - Ta);
    return K * (Ts - Tn);
}

/* Exterior surface: convection to outdoor air, long-wave to sky (view factor F) and ground,
   absorbed solar qs [W/m2]. Returns the flux into the node. */
static double outer_surface(const Model *m, double Tn, double K, double Tout, double Tsky,
                            double hc, double F, double qs) {
    double Tm = 0.5 * (Tn + Tout);
    double hr = 4.0 * m->p[P_epsExt] * SIGMA * Tm * Tm * Tm;
    double Ts = (hc * Tout + hr * ((1.0 - F) * Tout + F * Tsky) + qs + K * Tn) / (hc + hr + K);
    return K * (Ts - Tn);
}

static double heat_input(const Model *m, int z) {
    static const int iu[NZ] = {U_conHea_wes, U_conHea_hal, U_conHea_eas};
    static const int ip[NZ] = {P_QHeaMax_wes, P_QHeaMax_hal, P_QHeaMax_eas};
    double c = fmin(fmax(m->u[iu[z]], 0.0), 1.0);
    return c * m->p[ip[z]];
}

#ifdef WITH_COOLING
/* Cooling COP of the heat pumps: a fraction etaCarCoo of the Carnot COP between the fixed
   evaporating temperature TEvaCoo and a condenser dTConCoo above the outdoor air, with the lift
   at least dTLifMinCoo. Depends on the outdoor temperature only, so a model with a COP table
   over outdoor temperature can reproduce it. */
static double cop_cooling(const Model *m) {
    const double *p = m->p;
    double lift = fmax(m->u[U_weaTDryBul] + p[P_dTConCoo] - p[P_TEvaCoo], p[P_dTLifMinCoo]);
    return p[P_etaCarCoo] * p[P_TEvaCoo] / lift;
}

/* Heat removed by the cooler of zone z [W] (sensible only; the humidity is not dried). */
static double cool_input(const Model *m, int z) {
    static const int iu[NZ] = {U_conCoo_wes, U_conCoo_hal, U_conCoo_eas};
    static const int ip[NZ] = {P_QCooMax_wes, P_QCooMax_hal, P_QCooMax_eas};
    double c = fmin(fmax(m->u[iu[z]], 0.0), 1.0);
    return c * m->p[ip[z]];
}

static double cool_power(const Model *m, int z) { return cool_input(m, z) / cop_cooling(m); }
#else
/* The winter variant has no coolers: zero adds nothing, bit for bit. */
static double cool_input(const Model *m, int z) { (void)m; (void)z; return 0.0; }
#endif

static double sky_temperature(const Model *m) {
    double ir = m->u[U_weaHHorIR];
    if (ir > 0.0) return pow(ir / SIGMA, 0.25);
    return m->u[U_weaTBlaSky];
}

/* Facade azimuths from south, west positive: west, north, east [rad]. */
static const double gam[NZ] = {90.0 * DEG, 180.0 * DEG, -90.0 * DEG};

/* Right-hand side dx = f(t, x, u, p). */
static void derivatives(const Model *m, double t, const double *x, double *dx) {
    const double *p = m->p;
    static const int ach[NZ] = {P_ach_wes, P_ach_hal, P_ach_eas};
    double Tout = m->u[U_weaTDryBul], Tsky = sky_temperature(m);
    double v = fmax(m->u[U_weaWinSpe], 0.0);
    double hc = 4.0 + 4.0 * v;
    double Xout = humidity_ratio(Tout, m->u[U_weaRelHum]);
    double ghi = fmax(m->u[U_weaHGloHor], 0.0);
    Sun s = sun_position(m, t);
    double hIn = p[P_hIn];
    double Qair[NZ], qRad[NZ], qFlo[NZ], mInf[NZ];
    const double mDoo = RHO_AIR * p[P_VDoo];

    for (int z = 0; z < NZ; z++) {
        const double *xz = x + z * ZONE_STATES;
        double *dz = dx + z * ZONE_STATES;
        double Ta = xz[0];
        Facade f = facade(m, &s, gam[z]);
        double Qsol = m->AWin[z] * p[P_gWin] *
                      (incidence_modifier(f.cosInc) * f.beam + 0.87 * f.diff);
        double QradInt = m->u[U_intRadGai_wes + z];
        qRad[z] = (QradInt + (1.0 - p[P_fSolFlo]) * Qsol) / m->ARad[z];
        qFlo[z] = qRad[z] + p[P_fSolFlo] * Qsol / m->AFlo[z];
        double Q = 0.0, toAir;

        /* exterior wall */
        double qa = outer_surface(m, xz[1], m->wal.Ka, Tout, Tsky, hc, 0.5, p[P_absWal] * (f.beam + f.diff));
        double qb = inner_surface(xz[4], m->wal.Kb, Ta, hIn, qRad[z], &toAir);
        wall_rhs(&m->wal, xz + 1, qa, qb, dz + 1);
        Q += m->AOpq[z] * toAir;
        /* roof */
        qa = outer_surface(m, xz[5], m->roo.Ka, Tout, Tsky, hc, 1.0, p[P_absRoo] * ghi);
        qb = inner_surface(xz[7], m->roo.Kb, Ta, hIn, qRad[z], &toAir);
        wall_rhs(&m->roo, xz + 5, qa, qb, dz + 5);
        Q += m->AFlo[z] * toAir;
        /* slab on ground */
        qa = inner_surface(xz[8], m->sla.Ka, Ta, hIn, qFlo[z], &toAir);
        qb = m->sla.Kb * (p[P_TGro] - xz[12]);
        wall_rhs(&m->sla, xz + 8, qa, qb, dz + 8);
        Q += m->AFlo[z] * toAir;
        /* furniture */
        dz[13] = (hIn * (Ta - xz[13]) + qRad[z]) / p[P_cFur];
        Q += m->AFlo[z] * hIn * (xz[13] - Ta);
        /* window: U-value plus the long-wave loss to the sky through the outer film */
        double hrw = 4.0 * p[P_epsExt] * SIGMA * Tout * Tout * Tout;
        Q += m->AWin[z] * p[P_UWin] * ((Tout - Ta) - 0.5 * hrw / (hc + hrw) * (Tout - Tsky));
        /* infiltration */
        double achz = p[ach[z]] + p[P_achWin] * v; /* [1/h] */
        mInf[z] = RHO_AIR * m->V[z] * achz / 3600.0;
        Q += mInf[z] * CP_AIR * (Tout - Ta);
        /* heater, cooler and convective gains */
        Q += heat_input(m, z) - cool_input(m, z) + m->u[U_intConGai_wes + z];
        Qair[z] = Q;
    }
    /* partitions and doors between each office and the hall */
    for (int k = 0; k < 2; k++) {
        int zo = (k == 0) ? 0 : 2, zh = 1;
        const double *xp = x + PAR_OFFSET + 2 * k;
        double *dp = dx + PAR_OFFSET + 2 * k;
        double Tao = x[zo * ZONE_STATES], Tah = x[zh * ZONE_STATES];
        double toO, toH;
        double qa = inner_surface(xp[0], m->par.Ka, Tao, hIn, qRad[zo], &toO);
        double qb = inner_surface(xp[1], m->par.Kb, Tah, hIn, qRad[zh], &toH);
        wall_rhs(&m->par, xp, qa, qb, dp);
        Qair[zo] += p[P_APar] * toO + mDoo * CP_AIR * (Tah - Tao);
        Qair[zh] += p[P_APar] * toH + mDoo * CP_AIR * (Tao - Tah);
    }
    for (int z = 0; z < NZ; z++) {
        const double *xz = x + z * ZONE_STATES;
        double mAir = RHO_AIR * m->V[z];
        dx[z * ZONE_STATES] = Qair[z] / (mAir * CP_AIR);
        double mX = mInf[z] * (Xout - xz[14]) + m->u[U_intLatGai_wes + z] / H_FG;
        if (z != 1) mX += mDoo * (x[ZONE_STATES + 14] - xz[14]);
        else mX += mDoo * (x[14] + x[2 * ZONE_STATES + 14] - 2.0 * xz[14]);
        dx[z * ZONE_STATES + 14] = mX / mAir;
    }
}

/* Linear steady profile through a wall between side temperatures Ta and Tb with films. */
static void wall_profile(const Wall *w, double Ta, double Ra, double Tb, double Rb, double *T) {
    double R[MAX_NODES], Rtot;
    R[0] = Ra + 1.0 / w->Ka;
    for (int i = 1; i < w->n; i++) R[i] = R[i - 1] + 1.0 / w->K[i - 1];
    Rtot = R[w->n - 1] + 1.0 / w->Kb + Rb;
    for (int i = 0; i < w->n; i++) T[i] = Ta + (Tb - Ta) * R[i] / Rtot;
}

static void initial_state(Model *m) {
    static const int ist[NZ] = {P_TZon_wes_start, P_TZon_hal_start, P_TZon_eas_start};
    double Tout = m->u[U_weaTDryBul];
    double Xout = humidity_ratio(Tout, m->u[U_weaRelHum]);
    double Rin = 1.0 / m->p[P_hIn], Rout = 1.0 / 25.0;
    for (int z = 0; z < NZ; z++) {
        double *xz = m->x + z * ZONE_STATES, Tz = m->p[ist[z]];
        xz[0] = Tz;
        wall_profile(&m->wal, Tout, Rout, Tz, Rin, xz + 1);
        wall_profile(&m->roo, Tout, Rout, Tz, Rin, xz + 5);
        wall_profile(&m->sla, Tz, Rin, m->p[P_TGro], 0.0, xz + 8);
        xz[13] = Tz;
        xz[14] = Xout;
    }
    for (int k = 0; k < 2; k++) {
        int zo = (k == 0) ? 0 : 2;
        wall_profile(&m->par, m->p[ist[zo]], Rin, m->p[ist[1]], Rin, m->x + PAR_OFFSET + 2 * k);
    }
}

/* ---------------------------------------------------------------- FMI plumbing */

static void logmsg(Model *m, fmi2Status st, const char *msg) {
    if (m && m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, st, "logStatusError", msg);
}

static int check_state(Model *m) {
    for (int i = 0; i < NX; i++) {
        if (!isfinite(m->x[i])) {
            char buf[160];
            snprintf(buf, sizeof buf, "state %d is not finite at t = %g s", i, m->time);
            logmsg(m, fmi2Error, buf);
            return 0;
        }
    }
    return 1;
}

static int is_valid_vr(fmi2ValueReference vr) {
    return vr < NU || (vr >= VR_OUTPUT && vr < VR_OUTPUT + NY) ||
           (vr >= VR_LOCAL && vr < VR_LOCAL + NL) || (vr >= VR_PARAM && vr < VR_PARAM + NP) ||
           (vr >= VR_STATE && vr < VR_STATE + NX) || (vr >= VR_DER && vr < VR_DER + NX);
}

static double get_value(Model *m, fmi2ValueReference vr, const double *dx) {
    if (vr < NU) return m->u[vr];
    if (vr >= VR_OUTPUT && vr < VR_OUTPUT + NY) {
        int k = (int)(vr - VR_OUTPUT);
        if (k < NZ) return m->x[k * ZONE_STATES];
        if (k < 2 * NZ) return heat_input(m, k - NZ) / m->p[P_etaHea];
#ifdef WITH_COOLING
        if (k > 2 * NZ) return cool_power(m, k - 2 * NZ - 1); /* PCoo after PTot */
        return (heat_input(m, 0) + heat_input(m, 1) + heat_input(m, 2)) / m->p[P_etaHea] +
               (cool_power(m, 0) + cool_power(m, 1) + cool_power(m, 2));
#else
        return (heat_input(m, 0) + heat_input(m, 1) + heat_input(m, 2)) / m->p[P_etaHea];
#endif
    }
    if (vr >= VR_LOCAL && vr < VR_LOCAL + NL) {
        int k = (int)(vr - VR_LOCAL);
        if (k < NZ) return m->x[k * ZONE_STATES + 14];
        if (k < 2 * NZ) return heat_input(m, k - NZ);
        if (k < 3 * NZ) {
            Sun s = sun_position(m, m->time);
            Facade f = facade(m, &s, gam[k - 2 * NZ]);
            return f.beam + f.diff;
        }
#ifdef WITH_COOLING
        if (k < 4 * NZ) return cool_input(m, k - 3 * NZ);
        return cop_cooling(m);
#endif
    }
    if (vr >= VR_PARAM && vr < VR_PARAM + NP) return m->p[vr - VR_PARAM];
    if (vr >= VR_STATE && vr < VR_STATE + NX) return m->x[vr - VR_STATE];
    return dx[vr - VR_DER];
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c; (void)on; (void)n; (void)cat;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *cb,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)resources; (void)visible; (void)loggingOn;
    if (!cb || !guid || strcmp(guid, MODEL_GUID) != 0) {
        if (cb && cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError", "GUID mismatch");
        return NULL;
    }
    Model *m = (Model *)calloc(1, sizeof(Model));
    if (!m) return NULL;
    m->cb = *cb;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "emulator");
    m->isCS = (type == fmi2CoSimulation);
    memcpy(m->p, P_DEFAULT, sizeof m->p);
    memcpy(m->u, U_DEFAULT, sizeof m->u);
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean stopDef, fmi2Real tStop) {
    (void)tolDef; (void)tol; (void)stopDef; (void)tStop;
    ((Model *)c)->time = t0;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = (Model *)c;
    build(m);
    for (int z = 0; z < NZ; z++) {
        if (m->AFlo[z] <= 0.0 || m->V[z] <= 0.0) {
            logmsg(m, fmi2Error, "floor areas and room height must be positive");
            return fmi2Error;
        }
    }
    if (m->p[P_etaHea] <= 0.0 || m->p[P_dtMax] <= 0.0 || m->p[P_cFur] <= 0.0) {
        logmsg(m, fmi2Error, "etaHea, dtMax and cFur must be positive");
        return fmi2Error;
    }
#ifdef WITH_COOLING
    if (m->p[P_etaCarCoo] <= 0.0 || m->p[P_TEvaCoo] <= 0.0 || m->p[P_dTLifMinCoo] <= 0.0) {
        logmsg(m, fmi2Error, "etaCarCoo, TEvaCoo and dTLifMinCoo must be positive");
        return fmi2Error;
    }
    if (m->p[P_QCooMax_wes] < 0.0 || m->p[P_QCooMax_hal] < 0.0 || m->p[P_QCooMax_eas] < 0.0) {
        logmsg(m, fmi2Error, "the cooling capacities QCooMax_* must not be negative");
        return fmi2Error;
    }
#endif
    initial_state(m);
    m->initialized = 1;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = (Model *)c;
    memcpy(m->p, P_DEFAULT, sizeof m->p);
    memcpy(m->u, U_DEFAULT, sizeof m->u);
    m->initialized = 0;
    m->time = 0.0;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Model *m = (Model *)c;
    double dx[NX];
    int needDer = 0;
    for (size_t i = 0; i < nvr; i++) {
        if (!is_valid_vr(vr[i])) return fmi2Error;
        if (vr[i] >= VR_DER) needDer = 1;
    }
    if (needDer) {
        if (!m->initialized) build(m), initial_state(m);
        derivatives(m, m->time, m->x, dx);
    }
    for (size_t i = 0; i < nvr; i++) value[i] = get_value(m, vr[i], dx);
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Model *m = (Model *)c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] < NU) {
            m->u[vr[i]] = value[i];
        } else if (vr[i] >= VR_PARAM && vr[i] < VR_PARAM + NP && !m->initialized) {
            m->p[vr[i] - VR_PARAM] = value[i];
        } else {
            logmsg(m, fmi2Error, "variable cannot be set (not an input, or a fixed parameter after initialization)");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* The model has no Integer, Boolean or String variables. */
#define NO_VARIABLES(NAME, T)                                                          \
    fmi2Status NAME(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, T v[]) { \
        (void)c; (void)vr; (void)v;                                                    \
        return nvr ? fmi2Error : fmi2OK;                                               \
    }
NO_VARIABLES(fmi2GetInteger, fmi2Integer)
NO_VARIABLES(fmi2GetBoolean, fmi2Boolean)
NO_VARIABLES(fmi2GetString, fmi2String)
NO_VARIABLES(fmi2SetInteger, const fmi2Integer)
NO_VARIABLES(fmi2SetBoolean, const fmi2Boolean)
NO_VARIABLES(fmi2SetString, const fmi2String)

/* canGetAndSetFMUstate and providesDirectionalDerivative are false. */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)c; (void)s; (void)n;
    return fmi2Error;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)c; (void)s; (void)b; (void)n;
    return fmi2Error;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)c; (void)b; (void)n; (void)s;
    return fmi2Error;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real dv[], fmi2Real dz[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return fmi2Error;
}

/* ---------------------------------------------------------------- Model Exchange */

fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    (void)c;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSet, fmi2Boolean *enter,
                                       fmi2Boolean *terminate) {
    (void)noSet;
    *enter = fmi2False;
    *terminate = fmi2False;
    return check_state((Model *)c) ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { ((Model *)c)->time = t; return fmi2OK; }

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    if (nx != NX) return fmi2Error;
    memcpy(((Model *)c)->x, x, sizeof(double) * NX);
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    Model *m = (Model *)c;
    if (nx != NX) return fmi2Error;
    derivatives(m, m->time, m->x, dx);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
    (void)c; (void)z;
    return nz == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    if (nx != NX) return fmi2Error;
    memcpy(x, ((Model *)c)->x, sizeof(double) * NX);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    (void)c;
    if (nx != NX) return fmi2Error;
    for (size_t i = 0; i < nx; i++) x[i] = (i % ZONE_STATES == 14 && i < PAR_OFFSET) ? 0.01 : 300.0;
    return fmi2OK;
}

/* ---------------------------------------------------------------- Co-Simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)c; (void)vr; (void)nvr; (void)order; (void)value;
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)c; (void)vr; (void)nvr; (void)order; (void)value;
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Model *m = (Model *)c;
    (void)noSetPrior;
    if (h < 0.0) return fmi2Error;
    int n = (int)ceil(h / m->p[P_dtMax] - 1e-9);
    if (n < 1) n = 1;
    double dt = h / n, k1[NX], k2[NX], k3[NX], k4[NX], xt[NX];
    double *x = m->x;
    m->time = t;
    for (int s = 0; s < n; s++) {
        double ts = t + s * dt;
        derivatives(m, ts, x, k1);
        for (int i = 0; i < NX; i++) xt[i] = x[i] + 0.5 * dt * k1[i];
        derivatives(m, ts + 0.5 * dt, xt, k2);
        for (int i = 0; i < NX; i++) xt[i] = x[i] + 0.5 * dt * k2[i];
        derivatives(m, ts + 0.5 * dt, xt, k3);
        for (int i = 0; i < NX; i++) xt[i] = x[i] + dt * k3[i];
        derivatives(m, ts + dt, xt, k4);
        for (int i = 0; i < NX; i++) x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    m->time = t + h;
    return check_state(m) ? fmi2OK : fmi2Error;
}

fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    Model *m = (Model *)c;
    if (k == fmi2LastSuccessfulTime) { *v = m->time; return fmi2OK; }
    return fmi2Discard;
}

/* doStep always completes synchronously: no other status is available. */
#define NO_STATUS(NAME, T)                                                \
    fmi2Status NAME(fmi2Component c, const fmi2StatusKind k, T *v) {      \
        (void)c; (void)k; (void)v;                                        \
        return fmi2Discard;                                               \
    }
NO_STATUS(fmi2GetStatus, fmi2Status)
NO_STATUS(fmi2GetIntegerStatus, fmi2Integer)
NO_STATUS(fmi2GetBooleanStatus, fmi2Boolean)
NO_STATUS(fmi2GetStringStatus, fmi2String)
