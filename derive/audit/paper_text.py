# ruff: noqa: E501
"""The paper's printed formulas, quoted verbatim from the OCR'd paper file.

Text to quote, not code: each value is the LaTeX exactly as it reads in
``paper/ahmad-luo-coordinated-welding.md`` (display blocks without their ``$$``
fences; inline formulas with their ``$`` delimiters and surrounding words).
"""

PRINTED: dict[str, str] = {
    "34": r"""In our case this simplifies to:""",
    "55": r"""""",
    "6": r"""\begin{equation*}
{ }^{\text {Part }} \underline{P}_{\text {sur }}=(r \cos \alpha, r \sin \alpha, z)^{t} \tag{6}
\end{equation*}""",
    "7": r"""\begin{equation*}
\operatorname{surf}(r, \alpha, z)=0 \tag{7}
\end{equation*}""",
    "8": r"""\begin{equation*}
\underset{\text { sur }}{\mathbf{a}}=\frac{1}{\mathbf{a}_{\mathbf{o}}}\left[\frac{\partial z}{\partial r} \mathrm{r} \cos \alpha-\frac{\partial z}{\partial \alpha} \sin \alpha, \frac{\partial z}{\partial r} \mathrm{r} \sin \alpha+\frac{\partial z}{\partial \alpha} \cos \alpha,-r\right]^{t} \tag{8}
\end{equation*}""",
    "8-a0": r"""$a_{0}=\left\{\left(\frac{\partial z}{\partial r} r \cos \alpha-\frac{\partial z}{\partial \alpha} \sin \alpha\right)^{2}\right.$ $\left.+\left(\frac{\partial z}{\partial r} \mathbf{r} \sin \alpha+\left(\frac{\partial z}{\partial \alpha}\right) \cos \alpha\right)^{2}+\mathbf{r}^{2}\right\}^{1 / 2}$""",
    "9": r"""\begin{align*}
& \mathrm{z}=\mathrm{zcv}(\mathrm{t}) \\
& \alpha=\alpha \mathrm{cv}(\mathrm{t})  \tag{9}\\
& \mathrm{r}=\operatorname{rcv}(\mathrm{t})
\end{align*}""",
    "10": r"""$\underset{\sim}{o} \operatorname{sur}=\frac{1}{b_{0}}\left[\frac{d}{d t}(r \operatorname{cv}(t) \cdot \cos (\alpha c v(t))), \frac{d}{d t}(r \operatorname{cv}(t) \cdot \sin (\alpha \operatorname{cv}(t))), \frac{d}{d t}(\operatorname{zcv}(t))\right]$
$b_{0}=+\left\{\left(\frac{d}{d t} \operatorname{zcv}(\mathrm{t})\right)^{2}+\left(\frac{d}{d t}(\mathrm{rcv}(\mathrm{t}) \cdot \cos (\alpha \mathrm{cv}(\mathrm{t})))\right)^{2}+\left(\frac{\mathrm{d}}{\mathrm{dt}}(\mathrm{rcv}(\mathrm{t}) \cdot \sin (\alpha \operatorname{cv}(\mathrm{t})))\right)^{2 / 1 / 2}\right\}^{2}$""",
    "11": r"""$\underset{\sim}{n} \operatorname{sur}=\underset{\sim}{\operatorname{sur}} \times \underset{\sim}{\operatorname{a}}$""",
    "12": r"""\begin{equation*}
\mathbf{x}_{\mathrm{w}}=\delta_{\mathrm{w}} \sin \left(\frac{2 \pi \mathrm{~V}_{\mathrm{p}} \mathrm{t}}{\mathrm{l}_{\mathrm{w}}}\right) \tag{12}
\end{equation*}""",
    "13": r"""${ }^{\text {Part }} \underline{P}_{\text {weld }}={ }^{\text {Part }}{ }_{\mathrm{P}}^{\text {sur }}=\left[\underline{\mathrm{n}}_{\text {sur }}, \underline{o}_{\text {sur }}, \underline{\mathrm{a}}_{\text {sur }}\right]\left[\delta_{\mathrm{w}} \sin \frac{2 \pi \mathrm{~V}_{\mathrm{p}} \mathrm{t}}{\mathrm{l}_{\mathrm{w}}}, 0,0\right]^{\mathrm{t}}$""",
    "14": r"""{ }^{\mathrm{o}} \mathbf{R}_{\text {Torg }}{ }^{\operatorname{Torg}} \mathbf{R}_{\mathrm{Tbl}}{ }^{\text {Tb }} \mathbf{R}_{\text {Part }}{ }^{\text {Part }} \mathbf{R}_{\text {sur }}=\left[\begin{array}{ccc}
\mathbf{c}_{\psi} & -\mathrm{s}_{\psi} & 0  \tag{14}\\
\mathbf{s}_{\psi} & \mathrm{c}_{\psi} & 0 \\
0 & 0 & 1
\end{array}\right]=\mathbf{R}_{\mathbf{F}}""",
    "15": r"""\begin{align*}
& { }^{\operatorname{Torg}} \mathbf{R}_{\text {Tbl }}=\left({ }^{0} \mathbf{R}_{\text {Torg }}\right)^{-1} \mathbf{R}_{\mathbf{F}}\left({ }^{\text {Tbl }} \mathbf{R}_{\text {Part }}{ }^{\text {Part }} \mathbf{R}_{\text {sur }}\right)^{-1} \\
& \text { If the matrices } \quad\left({ }^{0} \mathbf{R}_{\text {Torg }}\right)^{-1}=\left[\mathrm{u}_{\mathrm{ij}}\right]: i, j=1 \ldots 3 \quad \text { and, } \\
& \left({ }^{\mathrm{Tb}} \mathbf{R}_{\text {Part }}{ }^{\text {Part }} \mathbf{R}_{\text {sur }}\right)^{-1}=\left[\mathrm{q}_{\mathrm{ij}}\right]: \quad \mathrm{i}, \mathrm{j}=1 \ldots 3 \text { and } \mathbf{R}_{\mathrm{F}}=\left[\mathrm{r}_{\mathrm{ij}}\right]: \mathrm{i}, \mathrm{j}=1 \ldots 3 \\
& \text { then, } \\
& \operatorname{Torg}_{\mathbf{R}_{\text {Tbl }}}=\left[\sum_{j}^{3} \sum_{i}^{3} u_{i} r_{i j} q_{j}\right] \tag{15}
\end{align*}""",
    "16": r"""{ }^{B} T_{6}=\prod_{i=0}^{5}{ }^{i} A_{i+1}=\left[\begin{array}{cccc}
n_{x} & o_{x} & a_{x} & p_{x}  \tag{16}\\
n_{y} & o_{y} & a_{y} & p_{y} \\
n_{z} & o_{z} & a_{z} & p_{z} \\
0 & 0 & 0 & 1
\end{array}\right]=\left[\begin{array}{cccc}
n & 0 & a & p \\
0 & 0 & 0 & 1
\end{array}\right]""",
    "17": r"""$\theta_{1}=\operatorname{atan} 2\left(p_{y}, p_{x}\right)$""",
    "18": r"""$\theta_{23}=\operatorname{atan} 2\left\{\left(\mathrm{a}_{2}^{2}-\mathrm{d}_{4}^{2}-\left(\mathrm{H}_{1}^{2}+\mathrm{H}_{2}^{2}\right)\right\},\left(4 \mathrm{~d}_{4}^{2}\left(\mathrm{H}_{1}^{2}+\mathrm{H}_{2}^{2}\right)-\left(\mathrm{a}_{2}^{2}-\mathrm{d}_{4}^{2}-\mathrm{H}_{1}^{2}-\mathrm{H}_{2}^{2}\right)^{2}\right)^{1 / 2}\right\}$
\begin{equation*}
+\operatorname{atan} 2\left(\mathrm{H}_{2}, \mathrm{H}_{1}\right) \tag{18}
\end{equation*}""",
    "18-H": r"""$H_{1}=c_{1} p_{x}+s_{1} p_{y}$""",
    "19": r"""\begin{equation*}
\left|\frac{\mathrm{a}_{2}^{2}-\mathrm{d}_{4}^{2}-\mathrm{H}^{2}}{2 \mathrm{~d}_{4} \mathrm{H}}\right|<1 \tag{19}
\end{equation*}""",
    "20": r"""\begin{equation*}
\cos \mathrm{A}=\frac{\mathrm{d}_{4}^{2}+\mathrm{H}^{2}-\mathrm{a}_{2}^{2}}{2 \mathrm{~d}_{4} \mathrm{H}}=\omega \tag{20}
\end{equation*}""",
    "21": r"""\begin{equation*}
\mathrm{H}>\mathrm{a}_{2}+\mathrm{d}_{4} \tag{21}
\end{equation*}""",
    "22": r"""\begin{equation*}
\mathrm{H}=\mathrm{C}=\frac{1}{2}\left(\mathrm{a}_{2}+\mathrm{d}_{4}\right) \tag{22}
\end{equation*}""",
    "23": r"""\begin{equation*}
\mathrm{p}_{\mathrm{x}}^{2}+\mathrm{p}_{\mathrm{y}}^{2} \geqq \delta_{1}>0 \tag{23}
\end{equation*}""",
    "24": r"""\begin{equation*}
\left|\theta_{5}\right| \geqq \delta_{5}>0 \text { or }\left|\cos \theta_{5}\right| \leqq \delta_{5} \tag{24}
\end{equation*}""",
    "25": r"""{ }^{0} \mathbf{T}_{\text {track }}{ }^{\mathbf{B}} \mathbf{T}_{6}=\left[\begin{array}{cc}
{ }^{\mathrm{o}} \mathbf{R}_{\mathrm{w}} & { }^{\mathrm{o}}{\underset{\sim}{\mathbf{P}}}_{\mathrm{w}}  \tag{25}\\
\mathbf{0} & \mathbf{1}
\end{array}\right]""",
    "26": r"""\begin{equation*}
{ }^{\mathrm{B}} \mathbf{R}_{6}=\left({ }^{\mathrm{O}} \mathbf{R}_{\text {track }}\right)^{\mathrm{t}}{ }^{\mathrm{O}} \mathbf{R}_{\mathrm{w}} \tag{26}
\end{equation*}""",
    "27": r"""\begin{equation*}
{\underset{\sim}{B}}_{\mathrm{B}}^{\mathbf{P}}=\left({ }^{\mathrm{O}} \mathbf{R}_{\text {track }}\right)^{\mathrm{t}}\left({ }^{\mathrm{O}} \underset{\sim}{\mathbf{P}}-{ }^{\mathrm{o}} \underset{\sim_{\text {track }}}{\mathbf{P}}\right) \tag{27}
\end{equation*}""",
    "28": r"""Z=\left[\begin{array}{cc}
\mathbf{R}_{z} & {\underset{z}{\sim}}_{z}^{0}  \tag{28}\\
1
\end{array}\right] \text { and } A_{0}=\left[\begin{array}{cc}
\mathbf{R}_{0} & \stackrel{e}{\sim}{ }_{3} \mathrm{~d}_{t} \\
0 & 1
\end{array}\right]
${\underset{\sim}{e}}_{3}=(0,0,1)^{t}, \quad \mathbf{R}_{z}=\operatorname{rot}\left(z, \theta_{z}\right), \quad \mathbf{R}_{0}=\operatorname{rot}\left(x^{\prime},-\frac{\pi}{2}\right), \quad$ and $\quad \underset{z}{\mathbf{P}_{z}}=\operatorname{trans}\left(x^{\prime}, a_{q}\right)$. Note $\mathbf{R}_{\mathrm{z}}, \mathbf{R}_{0}$ and $\underset{\sim}{\mathbf{P}}$ can be any constant matrices. Thus we have,""",
    "28-ZA0": r"""$Z$ and $\mathbf{A}_{0}$, i.e. ${ }^{\mathrm{O}} \mathbf{T}_{\text {track }}=\mathrm{ZA}_{\mathbf{0}}$,""",
    "29": r"""\begin{equation*}
{ }^{\mathbf{o}} \underset{\sim}{\mathbf{P} \text { track }}=\underset{\sim}{\mathbf{P}}+\mathbf{R}_{z} \underset{\sim}{e}{ }_{3} d_{t} \tag{29}
\end{equation*}""",
    "30": r"""\begin{equation*}
{ }^{\mathbf{B}}{\underset{\sim}{\mathbf{P}}}_{\mathrm{P}}=\left(\mathbf{R}_{\mathbf{z}} \mathbf{R}_{0}\right)^{\mathrm{t}}\left({ }^{0}{\underset{\sim}{\mathbf{P}}}_{w}-{ }^{0}{\underset{\sim}{\mathbf{P}}}_{z}-\mathbf{R}_{z} \underset{\sim}{e} \mathrm{~d}_{\mathrm{t}}\right)=\left(\mathrm{p}_{\mathrm{x}}, \mathrm{p}_{\mathrm{y}}, \mathrm{p}_{z}\right)^{\mathrm{t}} \tag{30}
\end{equation*}""",
    "31": r"""\begin{equation*}
\text { If } \phi(x)=H^{2}-C^{2}=\left(p_{x}^{2}+p_{y}^{2}+\left(p_{z}-d_{1}\right)^{2}-C^{2}\right) \tag{31}
\end{equation*}""",
    "32": r"""minimize $f(\underset{\sim}{x})=\frac{1}{2} \phi(x)^{2}$""",
    "33": r"""\underset{\sim}{\mathrm{h}}(\underset{\sim}{x})={ }^{0} \mathbf{T}_{\text {track }}{ }^{\mathrm{B}} \mathbf{T}_{6}-\left[\begin{array}{cc}
\mathbf{R}_{w} & \stackrel{\mathbf{P}}{\mathrm{w}}  \tag{33}\\
0 & 1
\end{array}\right]=0""",
    "35": r"""g(\underset{\sim}{x})=\left[\begin{array}{c}
\delta_{1}^{2}-\left(p_{x}^{2}+p_{y}^{2}\right)  \tag{35}\\
\left|\cos \theta_{5}\right|-\delta_{5}^{\prime} \\
\left|d_{t}\right|-\delta_{t}
\end{array}\right] \leqq\left[\begin{array}{l}
0 \\
0 \\
0
\end{array}\right]""",
    "36": r"""\begin{equation*}
\nabla \mathrm{f}\left({\underset{\sim}{x}}^{*}\right)+{\underset{\sim}{\lambda}}^{\mathrm{t}} \nabla \underset{\sim}{\mathrm{~h}}\left(\mathbf{x}^{*}\right)=0 \tag{36}
\end{equation*}""",
    "37": r"""\begin{equation*}
\lambda=-4 \phi(\underset{\sim}{x})\left[p_{x}, p_{y},\left(p_{z}-d_{1}\right)\right]^{\mathrm{T}} \quad \text { and } \quad \lambda^{\mathrm{T}} \mathrm{R}_{0}^{\mathrm{T}} \mathrm{e}_{3}=0 \tag{37}
\end{equation*}""",
    "38": r"""\text { (a) } \phi(x)=0 \text {, or (b) } \underset{\sim}{e^{T}} \mathbf{R}_{0}\left[\begin{array}{c}
p_{x}  \tag{38}\\
p_{y} \\
p_{z}-d_{1}
\end{array}\right]=0""",
    "39": r"""\begin{equation*}
\mathrm{d}_{\mathrm{tb}}=\left({\underset{\sim}{\mathrm{w}}}_{\mathbf{P}}-\underset{\mathrm{z}}{\mathbf{P}}\right)^{\mathrm{t}} \mathbf{R}_{\mathrm{z}}{\underset{\sim}{e}}^{\mathbf{e}}-\mathrm{R}_{0}(3,3) \mathrm{d}_{1} \tag{39}
\end{equation*}""",
    "40": r"""\begin{equation*}
\mathrm{d}_{\mathrm{ta}}=\mathrm{d}_{\mathrm{tb}} \pm \sqrt{\mathrm{d}_{\mathrm{tb}}^{2}+\mathrm{C}^{2}-\mathrm{H}_{\mathrm{w}}^{2}-\left(\mathrm{a}_{\mathrm{q}}^{2}-2 \mathrm{a}_{\mathrm{q}} \sqrt{\left.\mathrm{x}_{\mathrm{w}}^{2}+\mathrm{y}_{\mathrm{w}}^{2}-\mathrm{d}_{\mathrm{tb}}^{2}\right)}\right.} \tag{40}
\end{equation*}""",
    "41": r"""\begin{equation*}
\mathrm{M}=\nabla \underset{\sim}{\mathrm{h}} \cdot \underset{\sim}{\mathbf{x}}=0 \tag{41}
\end{equation*}""",
    "42": r"""\left[\begin{array}{l}
p_{x}  \tag{42}\\
p_{y} \\
p_{z}
\end{array}\right]=-\left[\begin{array}{l}
R_{0}(3,1) \\
R_{0}(3,2) \\
R_{0}(3,3)
\end{array}\right] d_{t} \quad \forall \quad{\underset{\sim}{x}}^{*} \in M""",
    "43": r"""\begin{equation*}
\min f(\underset{\sim}{x}) \mid \underset{\sim}{h}(\underset{\sim}{x})=0 ; g_{1}(\underset{\sim}{x})=\delta_{1}^{2}-\left(p_{x}^{2}+p_{y}^{2}\right) \leqq 0 \tag{43}
\end{equation*}""",
    "44": r"""\left[\begin{array}{l}
\mathbf{p}_{x}  \tag{44}\\
\mathbf{p}_{y} \\
p_{z}
\end{array}\right]=\left[\begin{array}{c}
\alpha_{x}+\beta_{x} d_{t} \\
\alpha_{y}+\beta_{y} d_{t} \\
\alpha_{z}+\beta_{z} d_{t}
\end{array}\right]""",
    "45": r"""where $\underset{\sim}{\alpha}=-\left(\mathrm{R}_{\mathrm{z}} \mathrm{R}_{0}\right)^{t}\left({\underset{\sim}{w}}_{\mathbf{P}}-{\underset{\sim}{P}}_{g}\right)$ and $\underset{\sim}{\beta}=\left[\mathrm{R}_{0}(3,1), \mathrm{R}_{0}(3,2), \mathrm{R}_{0}(3,3)\right]^{\mathrm{t}}$""",
    "46": r"""\begin{equation*}
\mathbf{p}_{\mathbf{x}}^{2}+\mathbf{p}_{\mathrm{y}}^{2}=\delta_{\mathbf{1}}^{2} \tag{46}
\end{equation*}""",
    "47": r"""\begin{equation*}
d_{t}=\frac{-\left(\alpha_{x} \beta_{x}+\alpha_{y} \beta_{y}\right) \pm \sqrt{\left(\alpha_{x} \beta_{x}+\alpha_{y} \beta_{y}\right)^{2}-\left(\beta_{x}^{2}+\beta_{y}^{2}\right)\left(\alpha_{x}^{2}+\alpha_{y}^{2}-\delta_{1}^{2}\right)}}{\left(\beta_{x}^{2}+\beta_{y}^{2}\right)} \tag{47}
\end{equation*}""",
    "48": r"""\begin{equation*}
\cos \theta_{5}=\left\{\frac{\varsigma_{1} \eta_{23}-\mathrm{a}_{2} \varsigma_{23}}{2 \mathrm{~d}_{4} \mathrm{H}^{2} \mathrm{H}_{1}}\right\} \tag{48}
\end{equation*}""",
    "49": r"""\begin{equation*}
\min f(\underset{\sim}{x})\left|\underset{\sim}{h}(\underset{\sim}{x})=0 ; g_{2}(\underset{\sim}{x})=\left|\cos \theta_{5}\right|-\delta_{5} \leqq 0\right. \tag{49}
\end{equation*}""",
    "50": r"""We can determine ${ }^{\operatorname{Torg}} \mathrm{R}_{\mathrm{Tb}}$ in Eq. (14), therefore the joint variables of the table can be computed as""",
    "51": r"""\begin{equation*}
\operatorname{surf}(\mathrm{r}, \alpha, \mathrm{z})=\mathrm{r}-\frac{1}{100^{2}}(\mathrm{z}-1000)^{2}-100=0 \tag{51}
\end{equation*}""",
    "52-53": r"""\begin{align*}
& \mathbf{r}=\operatorname{rcurv}(\lambda)=\frac{1}{100^{2}}(\lambda-1000)^{2}+100  \tag{52}\\
& \alpha=\alpha \operatorname{curve}(\lambda)=k \lambda ; z=\operatorname{zcurve}(\lambda)=\lambda \tag{53}
\end{align*}""",
    "54": r"""\begin{equation*}
s=\int \sqrt{d r^{2}+r^{2} d \alpha^{2}+d z^{2}}=\int_{0}^{2000}\left(\sqrt{\left[\frac{\operatorname{drcurv}(\lambda)}{d \lambda}\right]^{2}+k^{2}+1}\right) d \lambda \tag{54}
\end{equation*}""",
    "56": r"""\begin{equation*}
d_{\mathrm{tb}}=-\mathrm{x}_{\mathrm{w}} \sin \theta_{\mathrm{z}}+\mathrm{y}_{\mathrm{w}} \cos \theta_{\mathrm{z}} \tag{56}
\end{equation*}""",
    "57": r"""\begin{equation*}
d_{\mathrm{ta}}=d_{\mathrm{tb}} \pm \sqrt{\mathrm{d}_{\mathrm{tb}}^{2}+\mathrm{C}^{2}-H_{w}^{2}-\mathrm{a}_{\mathrm{q}}^{2}+2 \mathrm{a}_{\mathrm{q}}\left(\mathrm{y}_{\mathrm{w}} \cos \theta_{\mathrm{z}}+y_{\mathrm{w}} \sin \theta_{\mathrm{z}}\right)} \tag{57}
\end{equation*}""",
    "58": r"""\begin{equation*}
d_{t 1}=x_{w} \sin \theta_{z}-y_{w} \cos \theta_{z} \pm \sqrt{\delta_{1}^{2}-\left(x_{w} \cos \theta_{z}-y_{w} \sin \theta_{z}\right)^{2}} \tag{58}
\end{equation*}""",
    "appendix-cos": r"""\cos \theta_{5}=\frac{-\xi_{1} \eta_{23}+\mathrm{a}_{\mathbf{z}} \xi_{23} \mathrm{H}_{1}}{2 \mathrm{~d}_{4} \mathrm{H}_{1} \mathrm{H}^{2}}""",
    "appendix-defs": r"""\begin{aligned}
& \mathrm{H}_{1}=\operatorname{sgn}_{1} \sqrt{\mathrm{p}_{\mathrm{x}}^{2}+\mathrm{p}_{y}^{2}} \quad \operatorname{sgn}_{1}=\left\{\begin{array}{l}
+1 ; \text { shoulder up } \\
-1 ; \text { shoulder down }
\end{array}\right. \\
& \mathrm{H}_{2}=\mathrm{p}_{\mathrm{z}}-\mathrm{d}_{1} \\
& \mathrm{H}^{2}=\mathrm{H}_{1}^{2}+\mathrm{H}_{2}^{2} \\
& \xi_{1}=\mathrm{p}_{\mathrm{x}} \mathrm{a}_{\mathrm{x}}+\mathrm{p}_{\mathrm{y}} \mathrm{a}_{\mathrm{y}} \\
& \eta_{1}=\mathrm{p}_{\mathrm{x}} \mathrm{a}_{\mathrm{y}}-\mathrm{a}_{\mathrm{x}} \mathrm{p}_{\mathrm{y}} \\
& \xi_{\mathrm{D}}=\mathrm{H}^{2}+\mathrm{d}_{4}^{2}-\mathrm{a}_{2}^{2} \\
& \eta_{\mathrm{D}}=\mathrm{sgn}_{3} \sqrt{\left(4 \mathrm{~d}_{4}^{2} \mathrm{H}-\xi_{\mathrm{D}}^{2}\right)} \\
& \xi_{23}=\mathrm{H}_{1} \eta_{\mathrm{D}}+\mathrm{H}_{2} \xi_{\mathrm{D}} \\
& \therefore \\
& \eta_{23}=\mathrm{H}_{2} \eta_{\mathrm{D}}-\mathrm{H}_{1} \xi_{\mathrm{D}}
\end{aligned}""",
    "step2-stages": r"""\begin{aligned}
& \text { Stage (1) } \quad d_{t}^{\prime}= \begin{cases}d_{t a} & \text { if } \Delta \geqq 0 \\
d_{t b} & \text { if } \Delta<0\end{cases} \\
& \text { Stage (2) } \quad d_{t}= \begin{cases}d_{t \min } & \text { if } d_{t}^{\prime}<d_{t \min } \\
d_{t}^{\prime} & \text { if } d_{t \min } \leqq d_{t}^{\prime} \leqq d_{t \max } \\
d_{t \max } & \text { if } d_{t \max }<d_{t}^{\prime}\end{cases}
\end{aligned}""",
    "step3": r"""\underset{\sim}{\mathrm{a}}=\left(\mathbf{R}_{\mathrm{z}} \mathbf{R}_{\mathrm{o}}\right)^{\mathrm{T}} \mathbf{R}_{\mathrm{w}}{\underset{\sim}{\mathrm{e}}}_{3}""",
}
