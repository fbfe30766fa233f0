// Independent reference values for the diffusion tests, copied as literals from a table computed
// outside this project (mpmath at 50 digits by its author, cross-checked against
// tatsy/DiffusionApprox), so that the
// tests run on a clean checkout. Units: mm, mm^-1, R_d in mm^-2.
#pragma once

namespace dms_test {

struct RefChannel {
    double sigma_a, sigma_sp;
    double classicalRd[5];    // r = 0, 0.01, 0.1, 1, 10 mm; Jensen 3-digit F_dr (moments "fit")
    double betterRd[5];       // d'Eon-Irving polynomial moments (moments "fit")
    double betterRdExact[5];  // exact Fresnel moments
    double classicalTotal, betterTotal;  // closed forms (= quadrature to 15 digits); better: fit moments
    double sigma_tp, alpha_p;
    double classical[5];  // D, sigma_tr, A, z_r, z_v (z_v > 0: height above the surface)
    double better[8];     // D, sigma_tr, A, z_b, z_r, z_v (< 0), C_phi, C_E (fit moments)
};

struct RefMaterial {
    const char *name;
    double eta;
    RefChannel ch[3];
};

struct RefMoments {
    double eta, exact2C1, exact3C2, fit2C1, fit3C2, fdr, aBetterFit, aBetterExact, aClassicalJensen;
};

inline constexpr double kRefRadii[5] = {0, 0.01, 0.1, 1, 10};

// Generated from that independent table (mpmath, 50 digits, printed to 15
// significant digits). Keys: materials.<name>.channels.<C>.{classical_Rd, better_Rd,
// better_Rd_exact_fresnel_moments}.<r>, .classical_total.closed_form, .better_total.closed_form,
// .derived.{classical,better}.*
inline const RefMaterial kRefMaterials[] = {
    {"Marble", 1.3, {
        {0.0021, 2.19,  // channel R
         {0.400153681182535, 0.399877931062311, 0.374127930989672, 0.0405307226085692, 0.000125343701615914},  // classical_Rd
         {0.261102107299612, 0.260967729408912, 0.248338591533405, 0.0462024253023696, 0.000119810652595776},  // better_Rd
         {0.260725422558008, 0.260591376533296, 0.24799310865281, 0.0461997772693007, 0.000119857240064571},  // better_Rd_exact_fresnel_moments
         0.866540582666392, 0.871838578639518,  // classical_total, better_total (closed_form)
         2.1921, 0.999042014506637,  // derived.sigma_tp, alpha_p
         {0.152061189422624, 0.117516934949819, 2.60206438786006, 0.456183568267871, 2.03887559135688},  // derived.classical: D, sigma_tr, A, z_r, z_v
         {0.152206861836194, 0.117460685601686, 2.33898571446476, 0.712019350956739, 0.456183568267871, -1.88022227018135, 0.1386763327275, 0.351276077632029}},  // derived.better: D, sigma_tr, A, z_b, z_r, z_v, C_phi, C_E
        {0.0041, 2.62,  // channel G
         {0.572221446182717, 0.571655880391846, 0.520116124689694, 0.0409916266126308, 7.31454897775183e-5},  // classical_Rd
         {0.372765784700909, 0.372490408758755, 0.347166450297612, 0.0484448137278349, 6.96534047296899e-5},  // better_Rd
         {0.372226616491841, 0.371951920896806, 0.34668962103074, 0.0484471346101639, 6.96806847974596e-5},  // better_Rd_exact_fresnel_moments
         0.833804101647481, 0.83933750446271,  // classical_total, better_total (closed_form)
         2.6241, 0.998437559544225,  // derived.sigma_tp, alpha_p
         {0.127027679331326, 0.179656422095065, 2.60206438786006, 0.381083037993979, 1.70321984063619},  // derived.classical: D, sigma_tr, A, z_r, z_v
         {0.127226152516517, 0.179516235118035, 2.33898571446476, 0.595160306484896, 0.381083037993979, -1.57140365096377, 0.1386763327275, 0.351276077632029}},  // derived.better: D, sigma_tr, A, z_b, z_r, z_v, C_phi, C_E
        {0.0071, 3.0,  // channel B
         {0.749439762528503, 0.748465877277521, 0.661888287523115, 0.0408418369905301, 3.88564568423475e-5},  // classical_Rd
         {0.487173404736483, 0.486699752320806, 0.444092797197943, 0.0488865447527899, 3.69635385471843e-5},  // better_Rd
         {0.486466445540884, 0.485993963953474, 0.443490350455878, 0.0488919149009293, 3.69780670456746e-5},  // better_Rd_exact_fresnel_moments
         0.80099341628292, 0.806308814081888,  // classical_total, better_total (closed_form)
         3.0071, 0.99763892121978,  // derived.sigma_tp, alpha_p
         {0.11084876902442, 0.253083444737106, 2.60206438786006, 0.33254630707326, 1.48628884433954},  // derived.classical: D, sigma_tr, A, z_r, z_v
         {0.111110491700777, 0.25278519779621, 2.33898571446476, 0.519771705630546, 0.33254630707326, -1.37208971833435, 0.1386763327275, 0.351276077632029}},  // derived.better: D, sigma_tr, A, z_b, z_r, z_v, C_phi, C_E
    }},
    {"Skimmilk", 1.3, {
        {0.0014, 0.7,  // channel R
         {0.040822549738625, 0.0408196624910915, 0.040535569345648, 0.0231436912762123, 0.000360425710994528},  // classical_Rd
         {0.0265624378617347, 0.0265610330583953, 0.0264227137110068, 0.017483623866779, 0.000386272627654749},  // better_Rd
         {0.0265239489521315, 0.0265225476210841, 0.0263845697949264, 0.0174656867883639, 0.000386393030498899},  // better_Rd_exact_fresnel_moments
         0.814945955681555, 0.820410667442041,  // classical_total, better_total (closed_form)
         0.7014, 0.998003992015968,  // derived.sigma_tp, alpha_p
         {0.47523999619808, 0.0542759615299444, 2.60206438786006, 1.42571998859424, 6.37214026776934},  // derived.classical: D, sigma_tr, A, z_r, z_v
         {0.476188579024823, 0.054221874858284, 2.33898571446476, 2.22759656746067, 1.42571998859424, -5.88091312351558, 0.1386763327275, 0.351276077632029}},  // derived.better: D, sigma_tr, A, z_b, z_r, z_v, C_phi, C_E
        {0.0025, 1.22,  // channel G
         {0.123992439312951, 0.123965799589182, 0.12137679845, 0.0349676314772906, 0.000223497147146851},  // classical_Rd
         {0.0806689399794719, 0.0806559790459888, 0.0793938104893019, 0.0318964275776813, 0.000222068313372766},  // better_Rd
         {0.0805520274716535, 0.0805390985745006, 0.0792800396925674, 0.0318784773048705, 0.000222148977158618},  // better_Rd_exact_fresnel_moments
         0.81298419894088, 0.818433016219352,  // classical_total, better_total (closed_form)
         1.2225, 0.997955010224949,  // derived.sigma_tp, alpha_p
         {0.27266530334015, 0.0957535900110278, 2.60206438786006, 0.81799591002045, 3.65596661252631},  // derived.classical: D, sigma_tr, A, z_r, z_v
         {0.273222901097492, 0.0956558323642951, 2.33898571446476, 1.2781289250633, 0.81799591002045, -3.37425376014706, 0.1386763327275, 0.351276077632029}},  // derived.better: D, sigma_tr, A, z_b, z_r, z_v, C_phi, C_E
        {0.0142, 1.9,  // channel B
         {0.29890172354687, 0.298742938601913, 0.283713153684903, 0.036926961138744, 4.47631823602549e-5},  // classical_Rd
         {0.191810883814076, 0.191734226586399, 0.184442846231561, 0.0400004563710406, 4.37363393770867e-5},  // better_Rd
         {0.191527309866193, 0.19145084283105, 0.184177412417189, 0.03999314319517, 4.37528771826356e-5},  // better_Rd_exact_fresnel_moments
         0.682295164737145, 0.682772125501203,  // classical_total, better_total (closed_form)
         1.9142, 0.992581757392122,  // derived.sigma_tp, alpha_p
         {0.174137150419671, 0.285560711583369, 2.60206438786006, 0.522411451259012, 2.33487576210083},  // derived.classical: D, sigma_tr, A, z_r, z_v
         {0.175428942048528, 0.284507389006862, 2.33898571446476, 0.820651578710348, 0.522411451259012, -2.16371460867971, 0.1386763327275, 0.351276077632029}},  // derived.better: D, sigma_tr, A, z_b, z_r, z_v, C_phi, C_E
    }},
    {"Marble_eta1.5", 1.5, {
        {0.0021, 2.19,  // channel R
         {0.390746494709778, 0.39047125428816, 0.364771537071818, 0.0348466917379154, 0.000156695588116465},  // classical_Rd
         {0.200202109741779, 0.200100669592487, 0.19056894032474, 0.0384739769099778, 0.000154347107385653},  // better_Rd
         {0.199899302757714, 0.199798099655694, 0.190288474698841, 0.0384625106182734, 0.000154421843585384},  // better_Rd_exact_fresnel_moments
         0.830191456277295, 0.834582605971334,  // classical_total, better_total (closed_form)
         2.1921, 0.999042014506637,  // derived.sigma_tp, alpha_p
         {0.152061189422624, 0.117516934949819, 3.95949743759299, 0.456183568267871, 2.86452712777275},  // derived.classical: D, sigma_tr, A, z_r, z_v
         {0.152206861836194, 0.117460685601686, 3.62517097394803, 1.10355179512858, 0.456183568267871, -2.66328715852503, 0.100864851562501, 0.268695335648092}},  // derived.better: D, sigma_tr, A, z_b, z_r, z_v, C_phi, C_E
        {0.0041, 2.62,  // channel G
         {0.558788867133369, 0.558224343124735, 0.506787204746627, 0.0343300269471374, 9.2514432130611e-5},  // classical_Rd
         {0.28566002813856, 0.285452150972844, 0.266340717781499, 0.0414167500889721, 9.03450620578378e-5},  // better_Rd
         {0.285226694829349, 0.28501930358681, 0.265952062760285, 0.0414092766825967, 9.03897283093775e-5},  // better_Rd_exact_fresnel_moments
         0.790960196567364, 0.794442037658595,  // classical_total, better_total (closed_form)
         2.6241, 0.998437559544225,  // derived.sigma_tp, alpha_p
         {0.127027679331326, 0.179656422095065, 3.95949743759299, 0.381083037993979, 2.39294612125706},  // derived.classical: D, sigma_tr, A, z_r, z_v
         {0.127226152516517, 0.179516235118035, 3.62517097394803, 0.922433110459925, 0.381083037993979, -2.22594925891383, 0.100864851562501, 0.268695335648092}},  // derived.better: D, sigma_tr, A, z_b, z_r, z_v, C_phi, C_E
        {0.0071, 3.0,  // channel B
         {0.731893000099218, 0.730920900438899, 0.644518915849403, 0.0336750795913318, 4.94171441872812e-5},  // classical_Rd
         {0.373079477947676, 0.372721926001463, 0.340570138359246, 0.0427463266586564, 4.80998424520938e-5},  // better_Rd
         {0.372511458278506, 0.372154742479146, 0.340077092118119, 0.0427418281010715, 4.81238576920984e-5},  // better_Rd_exact_fresnel_moments
         0.752609944802782, 0.754400208070471,  // classical_total, better_total (closed_form)
         3.0071, 0.99763892121978,  // derived.sigma_tp, alpha_p
         {0.11084876902442, 0.253083444737106, 3.95949743759299, 0.33254630707326, 2.08816797472337},  // derived.classical: D, sigma_tr, A, z_r, z_v
         {0.111110491700777, 0.25278519779621, 3.62517097394803, 0.805589058829502, 0.33254630707326, -1.94372442473226, 0.100864851562501, 0.268695335648092}},  // derived.better: D, sigma_tr, A, z_b, z_r, z_v, C_phi, C_E
    }},
};

// fresnel_moments.<eta>: exact_2C1, exact_3C2, fit_2C1, fit_3C2, Fdr_Jensen_3digit (Fdr_pbrtv2_4digit at 0.75),
// A_better_fit, A_better_exact, A_classical_Jensen
inline const RefMoments kRefMoments[] = {
    {1.0, 3.47746333195159e-57, 5.32130372272557e-86, 0.00433299999999887, -0.00683999999986895, 0.00160000000000006, 0.997482089895648, 1.0, 1.00320512820513},
    {1.3, 0.444456701276903, 0.300266959367914, 0.445294669089998, 0.297447844735943, 0.444762840236686, 2.33898571446476, 2.34053216438133, 2.60206438786006},
    {1.5, 0.596345759707712, 0.464430522079691, 0.596540593749998, 0.462609328703817, 0.596733333333333, 3.62517097394803, 3.62793295821515, 3.95949743759299},
    {0.75, 0.0664584803816676, 0.0398672993194723, 0.0664350175781253, 0.0399076181640625, 0.0673444444444445, 1.11391026628517, 1.11389507318819, 0.053944386867853},
};

// fit_2C1_other_branch_eta_lt_1 / fit_3C2_other_branch_eta_lt_1 at eta = 1 (the eta < 1 polynomials).
inline constexpr double kRefFitOtherBranch2C1 = 0.000207000000000401;
inline constexpr double kRefFitOtherBranch3C2 = -0.000337999999999922;

// float32_naive_better_dipole_marble_R.values.<r>.mpmath (better dipole, fit moments, Marble R,
// eta 1.3): r in mm -> R_d in mm^-2.
inline constexpr double kRefMarbleRTail[][2] = {
    {1, 0.0462024253},          {10, 0.0001198106526},    {100, 1.870513431e-11},
    {300, 1.236944659e-22},     {800, 5.32992549e-49},    {1000, 2.135476391e-59}};

// energy_check_eta1_isotropic.<omega>: better_dipole_total_alpha2, classical_dipole_total
// (sigma_t' = 1, eta = 1; better dipole with exact moments C1 = C2 = 0; the classical value
// reproduces with Jensen's F_dr(1) = 0.0016; 10 digits).
inline constexpr double kRefEnergyCheck[][3] = {
    {0.5, 0.04598493015, 0.08773286672},
    {0.9, 0.3438057481, 0.3852911268},
    {0.99, 0.7378543901, 0.7464691054}};

}  // namespace dms_test
