# Every assertion of the paper, sentence by sentence (or the exact clause), in the paper's order:
# the claims that check it (ids of CLAIMS in figures/*.py), or why it is not testable here.
# Read by the replication report (figures/paper.py: INVENTORY) and asserted by
# paper_checks/test_inventory.py: every id here is a claim the pipeline finds, and every claim
# of the figures appears here.  Keys: section, text (verbatim), claims | not_testable, note.
- section: Abstract
  text: "When m grains hit a linear Hertzian chain of identical grains, m solitons are generated."
  claims: [fig1-two-solitons, fig2-hierarchy, beats-three-strikers-lines, hierarchy-m-solitons]
  note: "k = 2 (Fig. 1), k = 1…10 (Fig. 2: k primaries found for every k), k = 3 (beats_generic); no more than k: the (k+1)-th track is weak for k = 1…10 (hierarchy200)"
- section: Abstract
  text: "We studied the multisoliton propagation using a particle dynamic simulation."
  not_testable: "method statement; the pipeline is such a simulation (the paper's own gear4 at dt = 1e-4 is used in Figs. 1, 6 and the paper-method exponent sweeps)"
- section: Abstract
  text: "The speed of solitons depends not only on the number of colliding grains but also on the sequence of generation."
  claims: [fig2-depends-on-k, fig2-leading-grows, fig2-hierarchy]
- section: Abstract
  text: "We found the hierarchy and evolution of the solitons as well as the generation of secondary solitons."
  claims: [fig2-hierarchy, fig3-multi-trend, fig4-secondary-generation]
- section: Abstract
  text: "We also found the oscillation and beats in the kinetic energy of the chain, which come from the discreteness of the medium in comparison with the spatial spreading of the soliton."
  claims: [fig6-wavelength, fig7-beats, single-width]
  note: "the discreteness is what λ = c/f = 1 grain diameter measures; the spatial spreading is the soliton's width (half-maximum width 1.88 grains, compression on ~5 contacts: single_soliton)"
- section: I. Introduction
  text: "One of the simplest granular systems might be the one-dimensional chain of monosized elastic spheres."
  not_testable: "framing, not a result"
- section: I. Introduction
  text: "But the system is already complex enough due to the interactions of the adjacent spheres."
  not_testable: "framing, not a result"
- section: I. Introduction
  text: "The interaction of two contacting spheres is nonlinear to compression."
  not_testable: "model input (the Hertz law is assumed by the engine, not derived)"
- section: I. Introduction
  text: "Even if the spheres are made of perfectly elastic material, the contact geometry of the spheres generates the nonlinearity."
  not_testable: "contact mechanics [1], outside a chain simulation"
- section: I. Introduction
  text: "This kind of contact is called a Hertzian contact [1] and a one-dimensional array of Hertzian contacts a Hertzian chain."
  not_testable: "definition"
- section: I. Introduction
  text: "When a sphere collides with the chain, there arises a local compression which propagates along the chain."
  claims: [fig3-single-transient, single-c0-travelling-wave]
- section: I. Introduction
  text: "One is a linear approximation regime where the amplitude of the compression wave is much smaller than the static compression already present in the chain. The wave in this case can be approximated to a normal sound wave."
  not_testable: "the scene model has no static precompression; every scene is the paper's just-touching chain"
- section: I. Introduction
  text: "The other case is a nonlinear limit where the amplitude is larger than the static compression. One example of this case is that when all the spheres are just touching each other, i.e., the static compression is zero."
  not_testable: "definition of the regime every scene is in"
- section: I. Introduction
  text: "In this situation, all perturbations, no matter how small, will generate nonlinear wave."
  claims: [exponent-v0-hertz]
  note: "c ∝ v0^(1/5) holds down to v0 = 1e-6: no linear (amplitude-independent) regime at small v0"
- section: I. Introduction
  text: "Nesterenko showed that the nonlinear compression wave is a soliton [2] as was verified by experiment [3]."
  claims: [single-c0-travelling-wave]
  note: "our wave is the lattice's exact solitary wave at its amplitude; the experiment [3] is history, not testable here"
- section: I. Introduction
  text: "It is well known that when one sphere collides with the linear chain at one end, a sphere at the opposite side is ejected from the chain."
  claims: [ejection-one-striker]
  note: "the last grain leaves at 0.986 v0 with 97 % of the energy, the next at 0.149 v0 (2 %), two more very slowly; the striker recoils"
- section: I. Introduction
  text: "If two spheres collide, then two spheres will be ejected."
  claims: [ejection-two-strikers]
  note: "holds only as a count: the last two grains carry 97 % of the energy but leave at 1.23 v0 and 0.65 v0 (the Newton's cradle: both at v0), 14 more leave slowly; effective number 1.58"
- section: I. Introduction
  text: "How does the impact get transmitted through the chain?"
  not_testable: "a question, not an assertion"
- section: I. Introduction
  text: "Single-soliton propagation in the Hertzian chain was studied extensively [4]. On the other hand, the multisoliton problem, whereby two or more solitons simultaneously propagate along the chain, has not been studied much [5,6]."
  not_testable: "history of the literature"
- section: I. Introduction
  text: "In this work, we figure out what will occur when two or more spheres are colliding, and analyze the properties of the compressive solitons generated."
  not_testable: "statement of aim"
- section: II. Model system and analytic results
  text: "The elastic force between two contacting objects can be expressed as F = Pδ^n, where δ is the overlap of contacts. If n is 1, we get the normal Hook's law of a linear spring and P is a spring constant."
  not_testable: "model definition (the engine's force law; its implementation is unit-tested in tests/, not a paper claim)"
- section: II. Model system and analytic results
  text: "When n is equal to 3/2, it becomes the Hertzian contact force of spherical objects [1] and its P value is P = 2Y/(3(1−σ²)) √(R/2) (1)"
  not_testable: "contact mechanics input; Eq. (1) is used only to set steel-bead P in tests/test_stiff.py"
- section: II. Model system and analytic results
  text: "Let us consider a linear chain of spheres which are touching each other slightly. Each sphere will move according to the following the set of equations of motion: mu_i'' = P[u_{i−1} − u_i]^n − P[u_i − u_{i+1}]^n (2) … The bracket takes the argument value if it is positive. Otherwise it takes a value of zero. The first and second terms on the right-hand side of Eq. (2) will vanish for i = 1 and N, respectively."
  not_testable: "model definition: the engine integrates exactly Eq. (2) with free ends (unit tests against DOP853 in tests/)"
- section: II. Model system and analytic results
  text: "The velocity of the compression wave generated by a collision is given by [7] c = C_0(n)(P/m)^{1/2}A^{(n−1)/2}, (3) where A is the amplitude of the compression wave and C_0 is a constant which is a function of n."
  claims: [single-c0-travelling-wave, hierarchy-one-c0]
  note: "one C0 for every soliton: each primary of k = 1…10 and the secondary, from its own speed and amplitude (hierarchy200)"
- section: II. Model system and analytic results
  text: "When the force exponent n is equal to 1, which is the normal linear wave case governed by Hook's law, the propagation velocity c does not depend on the wave amplitude."
  claims: [linear-speed-independent, linear-disperses]
  note: "n = 1 (linear_springs): the leading compression maximum's speed over 4 decades of v0; the linear chain disperses the pulse, so it is the front's speed, not a soliton's"
- section: II. Model system and analytic results
  text: "If we express the amplitude A in terms of the impact velocity v_0 of the sphere using the energy conservation equation, ½mv_0² = PA^{n+1}/(n+1), (4) we get the impact velocity dependence as c = C_0'(n)(P/m)^{1/(n+1)}v_0^{(n−1)/(n+1)}, (5)"
  claims: [exponent-v0-hertz, exponent-v0-n2, exponent-v0-n2.5, exponent-v0-n3, single-eq4-amplitude]
  note: "the exponents hold; Eq. (4)'s A (0.435 at v0 = 1) is not the peak compression (0.2955): single-eq4-amplitude documents the difference"
- section: II. Model system and analytic results
  text: "where C_0'(n) = C_0(n)((n+1)/2)^{(n−1)/2(n+1)}. (6)"
  claims: [single-eq4-amplitude]
  note: "Eq. (6) follows from Eqs. (3)–(5) by substitution; with Eq. (4)'s A it gives C0' = 0.926, 10 % above the measured 0.8405 (the documented difference of single-eq4-amplitude)"
- section: II. Model system and analytic results
  text: "For the case of Hertzian contacts (n = 3/2), the velocity of the compression wave becomes c = C_0(3/2)(P/m)^{1/2}A^{1/4} = C'_0(3/2)(P/m)^{2/5}v_0^{1/5}. (7)"
  claims: [exponent-v0-hertz, exponent-P-hertz, exponent-m-hertz, exponent-v0-hertz-paper-method]
- section: II. Model system and analytic results
  text: "In this study, we solve the equations of motion by direct numerical simulation. We applied the fourth-order Gear predictor-corrector algorithm [8] to a 50-sphere chain."
  not_testable: "method statement; the method is reproduced (figures/fig1.yaml, fig6.yaml, exponents.yaml: gear4 at dt = 1e-4)"
- section: II. Model system and analytic results
  text: "When we needed more spheres for the velocity to settle down, we increased the grain number to 200."
  claims: [hierarchy-200-grains, fig2-settled]
  note: "at 200 grains (hierarchy200) the slow solitons of many strikers have not settled (documented difference); Fig. 2 runs 300 grains, where they have (fig2-settled)"
- section: II. Model system and analytic results
  text: "The simulation parameters are set to P = 10, m = 1, and 2R = 1. The infinitesimal integration time is set to 10^{-4}."
  not_testable: "parameters (figures/paper.yaml; the paper's step where the method is the paper's)"
- section: FIG. 1 caption
  text: "Compression wave propagation as a function of time. The contact index starts from 0 to 48, with 50 spheres."
  not_testable: "figure description and labelling: the paper's 49 contacts 0–48 lie between its 50 spheres; ours number the impact point 0 (README, Conventions)"
- section: III A. Velocity of solitons
  text: "When a sphere collides with the Hertzian chain, we found that the generated solitary wave has the same power exponents with respect to the impact velocity and the material constant as the continuum theory predicted."
  claims: [exponent-v0-hertz, exponent-P-hertz, exponent-m-hertz, exponent-v0-hertz-paper-method]
- section: III A. Velocity of solitons
  text: "When two spheres collide, two solitons are generated with some time delay between them. Figure 1 shows the propagation of the two solitons as a function of time and space."
  claims: [fig1-two-solitons]
- section: III A. Velocity of solitons
  text: "Its simulation parameters are P = 10, v_01 = 1, v_02 = 1, and Δx_12(t=0) = 0, where Δx_12(t=0) = 0 means that the two incoming spheres are just touching each other slightly."
  not_testable: "parameters (figures/fig1.yaml)"
- section: III A. Velocity of solitons
  text: "The occurrence of the two solitons can be explained in the following manner. After the first sphere starts to collide with the chain at t = 0, it is slowed down because of compression. The second sphere collides with the first one which is slowing down. This second impact generates a second compression of the sphere."
  not_testable: "explanation of a mechanism; the strikers' motion is not a recorded observable of any figure"
- section: III A. Velocity of solitons
  text: "These two compressions propagate and develop two solitary waves."
  claims: [fig1-two-solitons]
- section: III A. Velocity of solitons
  text: "These two solitons have the same power dependence on the impact velocity and the material constants as in the case of one colliding sphere."
  claims: [exponent-v0-hertz-21, exponent-v0-hertz-22, exponent-P-hertz-21, exponent-P-hertz-22, exponent-v0-hertz-paper-method-21, exponent-v0-hertz-paper-method-22]
- section: III A. Velocity of solitons
  text: "But the velocities are different for the one and two colliding sphere cases even though we keep the impact velocity the same."
  claims: [fig2-depends-on-k]
- section: III A. Velocity of solitons
  text: "The difference comes from the fact that the coefficient C'_0(3/2) in Eq. (7) depends on the number of colliding spheres and the sequential occurrence of the collisions. Figure 2 shows the hierarchical form of the coefficients."
  claims: [fig2-depends-on-k, fig2-leading-grows, fig2-hierarchy]
- section: FIG. 2 caption
  text: "At one particular colliding sphere number, the early generated solitons have larger coefficient values."
  claims: [fig2-hierarchy]
- section: III A. Velocity of solitons
  text: "If there is inhomogeneity such as local compression or mass difference, there will be an effective local potential barrier in the chain. When another compression wave passes through the barrier, there will be a scattering and variation of velocity [4]."
  not_testable: "cited result about inhomogeneous chains [4]; every scene here is a homogeneous chain"
- section: III A. Velocity of solitons
  text: "When multiple solitons propagate, one particular soliton experiences the compression or the dilation (the noncontacting gap between the consecutive grains) of the chain which was made by its neighbors."
  not_testable: "explanation; the local compression a soliton meets is not an observable defined here"
- section: III A. Velocity of solitons
  text: "We think that this scattering of overlapped potentials may cause the hierarchy of the coefficient."
  not_testable: "conjecture about a cause (the hierarchy itself is checked: fig2-hierarchy)"
- section: III A. Velocity of solitons
  text: "It is known that the boundary effect makes the compressional wave achieve its asymptotic velocity after it passes five or six grains from the boundary [9]. We can see this transient period from the trace which is labeled as 11 in Fig. 3."
  claims: [fig3-single-transient]
- section: III A. Velocity of solitons
  text: "On the contrary, multisolitons have a much longer transient period."
  claims: [fig3-multi-transient]
- section: III A. Velocity of solitons
  text: "While the soliton generated earlier becomes faster, the latter one becomes slower."
  claims: [fig3-multi-trend]
- section: III A. Velocity of solitons
  text: "This phenomenon is similar to the interaction of two solitons of Korteweg-de Vries type [5]."
  not_testable: "analogy with another equation; no KdV model here"
- section: FIG. 3 caption
  text: "Traces of maximum compression and its velocity at each contact point. The first value in the two-digit index represents the number of colliding spheres and the second one represents the sequence of generation."
  not_testable: "labelling convention (adopted: soliton kq, README Conventions)"
- section: III B. Generation of secondary solitons
  text: "Figure 4(a) shows the solitons generated by the collision of two slightly touching balls hitting the chain. Its magnified picture, Fig. 4(b), shows that the secondary soliton is generated at about the eighth contact from the impact point,"
  claims: [fig4-secondary-generation]
- section: III B. Generation of secondary solitons
  text: "and it is detached from the two primary solitons at around the 22nd contact."
  claims: [fig4-secondary-detachment]
- section: III B. Generation of secondary solitons
  text: "We observed that this is the same point where the velocity of the second soliton starts to decrease."
  claims: [fig4-second-slows]
  note: "differs from the paper (documented): soliton 22 is fastest near the secondary's generation, not at its detachment"
- section: III B. Generation of secondary solitons
  text: "Figure 4(c) has the same simulation conditions as (a) except for the initial gap of the two colliding grains, which is now Δx_12(t=0) = 0.3."
  not_testable: "parameters (figures/fig4.yaml)"
- section: III B. Generation of secondary solitons
  text: "With finite Δx, the second impact is made with an additional time delay after the first one. Eventually, this additional time delay makes the two solitons have larger initial spatial distance as compared with the no-gap case."
  claims: [two-gap-separation]
  note: "larger over the first contacts only (1–5 at Δx12 = 0.3); it reverses from contact 6 on (two_strikers)"
- section: III B. Generation of secondary solitons
  text: "Its magnified picture (d) with resolution the same as (b) shows that there are much smaller but still noticeable secondary waves."
  claims: [fig4-gap-weaker-secondary]
- section: III B. Generation of secondary solitons
  text: "It was reported that when two oppositely directed identical solitons collide in the center of the chain, there appear secondary solitons which are weaker in magnitude and much slower than the primary ones [6]."
  claims: [fig4-secondary-weaker, fig4-secondary-slower]
  note: "checked for our secondary soliton (two strikers), which the next sentence says is the same phenomenon; the head-on collision of [6] is not run here"
- section: III B. Generation of secondary solitons
  text: "Our results show that the generation of this secondary soliton is a general phenomenon which does not require two oppositely directed identical solitons. Only a slight touching of two propagating solitons is sufficient."
  claims: [fig4-secondary-generation, fig4-gap-weaker-secondary, two-secondary-needs-touching]
  note: "and it needs the touching: with Δx12 = 3.0 (no interaction of the strikers) there is no secondary (two_strikers)"
- section: III B. Generation of secondary solitons
  text: "In Fig. 5, the velocities of the two solitons approach that of a single soliton as Δx_12(t=0) increases."
  claims: [fig5-gap-single-speed, fig5-gap-monotone]
- section: III B. Generation of secondary solitons
  text: "But, the distance required for the solitons to reach their final velocity becomes longer."
  claims: [fig5-settling-longer]
  note: "differs from the paper (documented) over Fig. 5's whole sweep: longer up to Δx12 ≈ 0.8, then it collapses to a single soliton's"
- section: III B. Generation of secondary solitons
  text: "This implies that the repulsive interaction is decreased as the separation of the two solitons increases."
  not_testable: "inference: the interaction is not an observable defined here (its consequence, the approach to the one-ball speed, is fig5-gap-single-speed)"
- section: FIG. 5 caption
  text: "As the initial gap Δx_12(t=0) increases, all the velocities of solitons approach the value for the one-ball collision case. The upper one is the first generated soliton, and the lower one is the second generated one."
  claims: [fig5-gap-single-speed, fig5-gap-monotone]
  note: "the ordering upper = first generated is checked at Δx12 = 0 (fig2-hierarchy), not at every gap"
- section: III C. Beats in energy
  text: "We checked the energy and momentum conservation in our numerical study. The total energy and momentum are conserved as expected."
  claims: [conservation-energy, conservation-momentum]
- section: III C. Beats in energy
  text: "We find, however, oscillations in both the kinetic and potential energies."
  claims: [fig6-wavelength, fig6-potential-oscillates]
- section: III C. Beats in energy
  text: "Figure 6(a) shows the kinetic energy oscillation during the propagation of a soliton along the chain."
  claims: [fig6-wavelength]
- section: III C. Beats in energy
  text: "As previously mentioned, the boundary effect which appears as a transient part in the oscillation quickly fades out."
  claims: [single-ke-transient]
  note: "the KE oscillation's own transient (single_soliton); the speed's transient it refers back to is fig3-single-transient"
- section: III C. Beats in energy
  text: "The inset of the figure shows one full period of steady oscillation. Figure 6(b) shows the velocity profiles of the spheres at each time corresponding to a, b, and c in Fig. 6(a)."
  not_testable: "figure description (drawn: figures/fig6/drawing.py)"
- section: III C. Beats in energy
  text: "Two consecutive spheres indexed as 21 and 22 have most of the positive velocity throughout the chain."
  claims: [fig6-two-grains]
- section: III C. Beats in energy
  text: "The constraint of momentum conservation, Σp_i = const, makes the kinetic energy have its minimum value when the velocities are evenly distributed."
  claims: [fig6-ke-min-evenest]
  note: "for a fixed Σv, Σv² is least for equal v (Cauchy–Schwarz); checked as the ordering of the profiles a, b, c"
- section: III C. Beats in energy
  text: "In our example of Fig. 6(b), the more evenly distributed velocity profile which has a label b makes the total kinetic energy a minimum. The most uneven distributions at points a and c correspond to the maximum kinetic energy."
  claims: [fig6-ke-min-evenest]
- section: III C. Beats in energy
  text: "This energy oscillation comes from the relative discreteness of the chain with respect to the wavelength of the soliton."
  claims: [fig6-wavelength, single-width]
  note: "λ = c/f = 1 grain (fig6-wavelength) against a soliton whose half-maximum width is 1.88 grains (single-width): the spreading is comparable to the grain"
- section: III C. Beats in energy
  text: "Until now, the continuum approximation and analytic wave form analysis have not shown this discreteness."
  not_testable: "history of the literature"
- section: III C. Beats in energy
  text: "Since the wiggle in energy occurs during the time it takes for the maximum compression to pass over two adjacent spheres, the frequency of the kinetic energy oscillation is related to the velocity of the soliton as c = fλ, where f is the frequency of the energy oscillation and λ is the effective wavelength of the soliton in the energy transfer process. From Fig. 6, we find λ to be one grain diameter length which spans one or two grains."
  claims: [fig6-wavelength]
- section: III C. Beats in energy
  text: "This oscillation of kinetic energy also appears in the propagation of two solitons."
  claims: [fig7-beats]
- section: III C. Beats in energy
  text: "As we mentioned previously, when two solitons propagate they have two different velocities, whether they had the same initial value or not."
  claims: [fig2-hierarchy, two-unequal-velocities]
  note: "equal initial velocities (Fig. 2) and unequal ones, v01, v02 = 1.0, 0.7 and 0.7, 1.0 (two_strikers)"
- section: III C. Beats in energy
  text: "These different velocities will give rise to the oscillations of kinetic energy with different frequencies. Two neighboring frequency oscillations make beats as a function of the difference in frequencies. Figure 7 shows the beats which are generated during the propagation of two solitons."
  claims: [fig7-beats, two-unequal-beats]
  note: "equal strikers at four gaps (Fig. 7) and unequal ones in both orders (two_strikers)"
- section: FIG. 6 and FIG. 7 captions
  text: "(a) Kinetic energy of the chain along which a soliton propagates. … Beats of kinetic energy when two solitons propagate along the chain with four different initial conditions"
  not_testable: "figure descriptions (drawn: figures/fig6/drawing.py, figures/fig7/drawing.py)"
- section: IV. Conclusion
  text: "The multisoliton propagation problem in a linear Hertzian system shows various effects which were not seen in the propagation of a single soliton."
  claims: [fig3-multi-transient, fig4-secondary-generation, fig2-hierarchy]
- section: IV. Conclusion
  text: "After the boundary effect faded out, there exist some additional phenomena such as secondary soliton generation, the repulsion of two solitons, and a hierarchy in the velocity coefficient."
  claims: [fig4-secondary-generation, fig3-multi-trend, fig2-hierarchy]
  note: "'repulsion' read as the leading soliton speeding up and the trailing one slowing down (fig3-multi-trend)"
- section: IV. Conclusion
  text: "We delineate these as coming from the interaction between the two solitons."
  not_testable: "interpretation (its consequence, the one-ball speed once the strikers are far apart, is fig5-gap-single-speed)"
- section: IV. Conclusion
  text: "And we find a kinetic energy oscillation, which comes from the discreteness of the granular chain. Two solitons of different velocities make beats."
  claims: [fig6-wavelength, fig7-beats]
- section: IV. Conclusion
  text: "These oscillations and beats are generic to a granular chain."
  claims: [beats-three-strikers-lines, beats-three-strikers-differences, beats-other-n]
  note: "generic read as: also for three strikers and for another force exponent (n = 2)"
