/* ---- beamgen: the Rodas5P coefficients (Steinebach 2023, BIT Numer. Math. 63:27), the one source of them ----
 *
 * The W-transformed form of Hairer & Wanner IV.7, as OrdinaryDiffEq.jl's Rodas5PTableau. With W = I/(h gamma) - J,
 * J = df/dy at (t, y) and f_t = df/dt there, stage i (0-based) is
 *
 *     u_i = y + sum_{j<i} a[i][j] k_j         (i < 6);   u_6 = u_5 + k_5,  u_7 = u_6 + k_6
 *     W k_i = f(t + c[i] h, u_i) + h d[i] f_t + sum_{j<i} (C[i][j] / h) k_j
 *
 * and y_new = u_7 + k_7. The method is stiffly accurate, and k_7 is the error estimate (embedded order 4).
 * Dense output on the step: y(t + theta h) = (1 - theta) y + theta (y_new + (1 - theta) (g0 + theta (g1 + theta g2)))
 * with g_r = sum_j H[r][j] k_j. tests/runtime/rosenbrock.py reads these arrays for the tests of the method's
 * properties (tests/runtime/test_rodas.py); keep one initialiser per line, as below.
 */
#ifndef BEAMGEN_RODAS5P_TABLEAU_H
#define BEAMGEN_RODAS5P_TABLEAU_H

#define RODAS5P_GAMMA 0.21193756319429014
#define RODAS5P_ORDER 5
#define RODAS5P_EMBEDDED_ORDER 4

/* a[i][j], j < i, for the stages 1..5 (u_0 = y; u_6 and u_7 follow from the stiffly accurate form above) */
static const double rodas5p_a[6][8] = {
    {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {2.849394379747939, 0.45842242204463923, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {-6.954028509809101, 2.489845061869568, -10.358996098473584, 0.0, 0.0, 0.0, 0.0, 0.0},
    {2.8029986275628964, 0.5072464736228206, -0.3988312541770524, -0.04721187230404641, 0.0, 0.0, 0.0, 0.0},
    {-7.502846399306121, 2.561846144803919, -11.627539656261098, -0.18268767659942256, 0.030198172008377946, 0.0, 0.0, 0.0},
};
/* C[i][j], j < i */
static const double rodas5p_C[8][8] = {
    {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {-14.155112264123755, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {-17.97296035885952, -2.859693295451294, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {147.12150275711716, -1.41221402718213, 71.68940251302358, 0.0, 0.0, 0.0, 0.0, 0.0},
    {165.43517024871676, -0.4592823456491126, 42.90938336958603, -5.961986721573306, 0.0, 0.0, 0.0, 0.0},
    {24.854864614690072, -3.0009227002832186, 47.4931110020768, 5.5814197821558125, -0.6610691825249471, 0.0, 0.0, 0.0},
    {30.91273214028599, -3.1208243349937974, 77.79954646070892, 34.28646028294783, -19.097331116725623, -28.087943162872662, 0.0, 0.0},
    {37.80277123390563, -3.2571969029072276, 112.26918849496327, 66.9347231244047, -40.06618937091002, -54.66780262877968, -9.48861652309627, 0.0},
};
/* stage times c[i] (the last three stages sit at t + h) */
static const double rodas5p_c[8] = {0.0, 0.6358126895828704, 0.4095798393397535, 0.9769306725060716, 0.4288403609558664, 1.0, 1.0, 1.0};
/* d[i], the weights of h f_t (zero for the last three stages) */
static const double rodas5p_d[8] = {0.21193756319429014, -0.42387512638858027, -0.3384627126235924, 1.8046452872882734, 2.325825639765069, 0.0, 0.0, 0.0};
/* H[r][j]: the dense output's g_r = sum_j H[r][j] k_j */
static const double rodas5p_H[3][8] = {
    {25.948786856663858, -2.5579724845846235, 10.433815404888879, -2.3679251022685204, 0.524948541321073, 1.1241088310450404, 0.4272876194431874, -0.17202221070155493},
    {-9.91568850695171, -0.9689944594115154, 3.0438037242978453, -24.495224566215796, 20.176138334709044, 15.98066361424651, -6.789040303419874, -6.710236069923372},
    {11.419903575922262, 2.8879645146136994, 72.92137995996029, 80.12511834622643, -52.072871366152654, -59.78993625266729, -0.15582684282751913, 4.883087185713722},
};

#endif /* BEAMGEN_RODAS5P_TABLEAU_H */
