// weldgen view: animates a plan on a Canvas 2D (no WebGL, no library, no network).
//
// Data: the JSON element #weldgen-data written by weldgen/export/view.py. Units mm and
// rad; 4x4 matrices row-major nested lists (CONTRACT.md). Forward kinematics as in
// docs/conventions.md: O_T_tool = O_T_B(d) prod(arm DH) tool, O_T_Part = O_T_Torg
// prod(table DH) Tbl_T_Part, DH rows [alpha, a, d, offset] with
// A = Rz(theta + offset) Tz(d) Tx(a) Rx(alpha), theta = sign q for the arm (joint_sign).
// Drawing: faces and lines projected with a perspective camera, sorted far to near
// (painter's order), shaded by a light fixed to the camera. With the cell's bodies
// (D.bodies, the clearance check's: capsules, boxes, cylinders, meshes in named frames)
// they are drawn translucent in their frames, the part as its mesh; the stretches of
// D.clearance.too_close mark the bodies, the torch path and the plots.
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("weldgen-data").textContent);
  const F = D.frames;
  const nFrames = F.s.length;

  // ---- 4x4 matrices: flat arrays of 16, row-major --------------------------------
  function mat(rows) { return [].concat(rows[0], rows[1], rows[2], rows[3]); }
  function mul(A, B) {
    const C = new Array(16);
    for (let i = 0; i < 4; i++) {
      for (let j = 0; j < 4; j++) {
        let s = 0;
        for (let k = 0; k < 4; k++) { s += A[4 * i + k] * B[4 * k + j]; }
        C[4 * i + j] = s;
      }
    }
    return C;
  }
  function apply(T, p) {
    return [T[0] * p[0] + T[1] * p[1] + T[2] * p[2] + T[3],
            T[4] * p[0] + T[5] * p[1] + T[6] * p[2] + T[7],
            T[8] * p[0] + T[9] * p[1] + T[10] * p[2] + T[11]];
  }
  function rotate(T, v) {
    return [T[0] * v[0] + T[1] * v[1] + T[2] * v[2],
            T[4] * v[0] + T[5] * v[1] + T[6] * v[2],
            T[8] * v[0] + T[9] * v[1] + T[10] * v[2]];
  }
  function origin(T) { return [T[3], T[7], T[11]]; }
  function zAxis(T) { return [T[2], T[6], T[10]]; }
  function dhLink(theta, row) {
    const [alpha, a, d, off] = row;
    const ct = Math.cos(theta + off), st = Math.sin(theta + off);
    const ca = Math.cos(alpha), sa = Math.sin(alpha);
    return [ct, -st * ca, st * sa, a * ct,
            st, ct * ca, -ct * sa, a * st,
            0, sa, ca, d,
            0, 0, 0, 1];
  }
  // ---- vectors ---------------------------------------------------------------------
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const scale = (a, k) => [a[0] * k, a[1] * k, a[2] * k];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                           a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.sqrt(dot(a, a));
  const unit = (a) => scale(a, 1 / (norm(a) || 1));
  function basisFromZ(z) {
    const h = Math.abs(z[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    const x = unit(cross(h, z));
    return [x, cross(z, x)];
  }

  // ---- the cell at one frame (interpolated in s) -----------------------------------
  const armDH = D.arm.dh, armSign = D.arm.sign, tool = mat(D.arm.tool);
  const trackOrigin = mat(D.track.origin), trackAxis = D.track.axis;
  const tableBase = mat(D.table.base), tableDH = D.table.dh, tablePart = mat(D.table.part);
  let reach = 0;
  for (const row of armDH) { reach += Math.abs(row[1]) + Math.abs(row[2]); }
  const R = 0.05 * Math.max(reach / 2, 200);  // radius of the arm's links, mm

  function lerpRow(rows, k, f) {
    const a = rows[k], b = rows[Math.min(k + 1, nFrames - 1)];
    if (!Array.isArray(a)) { return a + f * (b - a); }
    return a.map((v, i) => v + f * (b[i] - v));
  }
  function locate(s) {  // frame index k and fraction f with s between frames k, k + 1
    const S = F.s;
    if (s <= S[0]) { return [0, 0]; }
    if (s >= S[nFrames - 1]) { return [Math.max(nFrames - 2, 0), nFrames > 1 ? 1 : 0]; }
    let lo = 0, hi = nFrames - 1;
    while (hi - lo > 1) { const m = (lo + hi) >> 1; if (S[m] <= s) { lo = m; } else { hi = m; } }
    return [lo, (s - S[lo]) / (S[hi] - S[lo])];
  }
  function pose(s) {
    const [k, f] = locate(s);
    const d = lerpRow(F.track_d, k, f), q = lerpRow(F.q, k, f), tq = lerpRow(F.table_q, k, f);
    const base = trackOrigin.slice();
    base[3] += trackAxis[0] * d; base[7] += trackAxis[1] * d; base[11] += trackAxis[2] * d;
    const arm = [base];
    for (let i = 0; i < 6; i++) { arm.push(mul(arm[i], dhLink(armSign[i] * q[i], armDH[i]))); }
    const table = [tableBase];
    for (let j = 0; j < tableDH.length; j++) { table.push(mul(table[j], dhLink(tq[j], tableDH[j]))); }
    const part = mul(table[table.length - 1], tablePart);
    return { k: k, f: f, s: s, d: d, q: q, tq: tq, arm: arm, tip: mul(arm[6], tool),
             table: table, part: part, reachable: F.reachable[k] };
  }
  const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  // The pose in O of a body's frame (weldgen.clearance.shapes.FRAMES): world, track (B),
  // arm1..arm6 (DH frames of the arm), table0 (Torg), table1..tableK, part.
  function frameOf(P, name) {
    if (name === "world") { return IDENTITY; }
    if (name === "track") { return P.arm[0]; }
    if (name === "part") { return P.part; }
    let m = /^arm([1-6])$/.exec(name);
    if (m) { return P.arm[parseInt(m[1], 10)]; }
    m = /^table([0-9]+)$/.exec(name);
    if (m && parseInt(m[1], 10) <= tableDH.length) { return P.table[parseInt(m[1], 10)]; }
    throw new Error("a body is fixed to frame " + name + ", which this cell does not have");
  }
  // The clearance: the stretches that are too close at arc length s, and the clearance.
  const CL = D.clearance, tooClose = CL ? CL.too_close : [];
  function closeAt(s) { return tooClose.filter((r) => r.s[0] <= s && s <= r.s[1]); }

  const showBodies = document.getElementById("bodies");
  if (!D.bodies) { document.getElementById("bodies-control").hidden = true; }
  document.body.dataset.bodies = String(D.bodies ? D.bodies.bodies.length : 0);

  // ---- scene primitives: world-frame polygons and lines -----------------------------
  const COLOURS = { arm: [242, 140, 26], joint: [70, 70, 70], track: [150, 150, 160],
                    table: [77, 115, 178], part: [200, 200, 190], torch: [50, 150, 80],
                    seam: [210, 30, 30], done: [120, 0, 0], path: [30, 120, 210],
                    close: [230, 0, 140], body: [120, 60, 170], mesh: [165, 165, 155] };
  function box(list, T, size, colour) {  // T: 4x4 of the box centre, size along its axes
    const h = size.map((v) => v / 2), c = [];
    for (const sx of [-1, 1]) { for (const sy of [-1, 1]) { for (const sz of [-1, 1]) {
      c.push(apply(T, [sx * h[0], sy * h[1], sz * h[2]]));
    } } }
    const faces = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
    const centre = origin(T);
    for (const f of faces) { list.push({ pts: f.map((i) => c[i]), colour: colour, centre: centre }); }
  }
  function cylinder(list, p, q, r, colour, sides) {
    const axis = sub(q, p), len = norm(axis);
    if (len < 1e-6) { return; }
    const [u, v] = basisFromZ(scale(axis, 1 / len));
    const n = sides || 14, ring0 = [], ring1 = [];
    for (let i = 0; i < n; i++) {
      const a = 2 * Math.PI * i / n;
      const off = add(scale(u, r * Math.cos(a)), scale(v, r * Math.sin(a)));
      ring0.push(add(p, off)); ring1.push(add(q, off));
    }
    const centre = scale(add(p, q), 0.5);
    for (let i = 0; i < n; i++) {
      const j = (i + 1) % n;
      list.push({ pts: [ring0[i], ring0[j], ring1[j], ring1[i]], colour: colour, centre: centre });
    }
    list.push({ pts: ring0.slice().reverse(), colour: colour, centre: centre });
    list.push({ pts: ring1, colour: colour, centre: centre });
  }
  function line(list, a, b, colour, width) { list.push({ line: [a, b], colour: colour, width: width }); }
  function sphere(list, c, r, colour) {  // a low polygon sphere about c
    const rings = 4, seg = 8, ring = (i) => Math.PI * i / rings;
    for (let i = 0; i < rings; i++) {
      for (let j = 0; j < seg; j++) {
        const corner = (a, b) => add(c, scale([Math.sin(ring(a)) * Math.cos(2 * Math.PI * b / seg),
                                                Math.sin(ring(a)) * Math.sin(2 * Math.PI * b / seg),
                                                Math.cos(ring(a))], r));
        list.push({ pts: [corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1)],
                    colour: colour, centre: c });
      }
    }
  }
  // Meshes: vertices as integers of mesh_step mm, faces flat (weldgen.export.view).
  const meshStep = D.bodies ? D.bodies.mesh_step : 1;
  function meshPoints(m) {
    const v = [];
    for (let i = 0; i + 2 < m.v.length; i += 3) {
      v.push([m.v[i] * meshStep, m.v[i + 1] * meshStep, m.v[i + 2] * meshStep]);
    }
    return v;
  }
  function mesh(list, T, v, f, colour, alpha) {
    const w = v.map((p) => apply(T, p));
    for (let i = 0; i + 2 < f.length; i += 3) {
      list.push({ pts: [w[f[i]], w[f[i + 1]], w[f[i + 2]]], colour: colour, twoSided: true,
                  alpha: alpha, thin: true });
    }
  }
  // Every body's shapes in its frame, translucent; magenta where it is too close.
  const bodyList = D.bodies ? D.bodies.bodies : [];
  for (const b of bodyList) {
    for (const sh of b.shapes) { if (sh.type === "mesh") { sh.points = meshPoints(sh); } }
  }
  const partMesh = D.bodies && D.bodies.part ? meshPoints(D.bodies.part) : null;
  function drawBody(list, T, body, hot) {
    const colour = hot ? COLOURS.close : COLOURS.body, alpha = hot ? 0.6 : 0.25, from = list.length;
    for (const sh of body.shapes) {
      if (sh.type === "capsule") {
        const a = apply(T, sh.a), b = apply(T, sh.b);
        cylinder(list, a, b, sh.radius, colour, 12);
        sphere(list, a, sh.radius, colour);
        sphere(list, b, sh.radius, colour);
      } else if (sh.type === "box") {
        box(list, mul(T, mat(sh.pose)), sh.half.map((h) => 2 * h), colour);
      } else if (sh.type === "cylinder") {
        const Tc = mul(T, mat(sh.pose));
        cylinder(list, apply(Tc, [0, 0, -sh.half_length]), apply(Tc, [0, 0, sh.half_length]),
                 sh.radius, colour, 16);
      } else if (sh.type === "mesh") {
        mesh(list, T, sh.points, sh.f, colour, alpha);
      }
    }
    for (let i = from; i < list.length; i++) { list[i].alpha = alpha; list[i].thin = true; }
  }

  // Seam ribbon (a strip of the part surface along the seam, in the part frame).
  const seamP = D.seam.point, seamN = D.seam.normal, ribbon = [];
  for (let k = 0; k < seamP.length; k++) {
    const a = seamP[Math.max(k - 1, 0)], b = seamP[Math.min(k + 1, seamP.length - 1)];
    const side = unit(cross(sub(b, a), seamN[k]));
    ribbon.push([add(seamP[k], scale(side, R)), add(seamP[k], scale(side, -R))]);
  }

  function buildScene(P) {
    const list = [];
    // Track rail between its limits.
    const [lo, hi] = D.track.limits;
    const mid = add(origin(trackOrigin), scale(trackAxis, (lo + hi) / 2));
    const down = scale(zAxis(trackOrigin), -1.5 * R);
    cylinder(list, add(add(mid, scale(trackAxis, -(hi - lo) / 2 - 3 * R)), down),
             add(add(mid, scale(trackAxis, (hi - lo) / 2 + 3 * R)), down), R, COLOURS.track, 4);
    const carriage = P.arm[0].slice();
    const cz = rotate(carriage, [0, 0, -0.5 * R]);
    carriage[3] += cz[0]; carriage[7] += cz[1]; carriage[11] += cz[2];
    box(list, carriage, [6 * R, 6 * R, R], COLOURS.track);
    // Arm links: along z of frame i-1 by d, then along x of the turned frame by a.
    for (let i = 0; i < 6; i++) {
      const T = P.arm[i], p0 = origin(T), z = zAxis(T);
      const pm = add(p0, scale(z, armDH[i][2])), p1 = origin(P.arm[i + 1]);
      cylinder(list, add(p0, scale(z, -1.2 * R)), add(p0, scale(z, 1.2 * R)), 1.2 * R, COLOURS.joint);
      cylinder(list, p0, pm, R, COLOURS.arm);
      cylinder(list, pm, p1, R, COLOURS.arm);
    }
    const flange = origin(P.arm[6]), tip = origin(P.tip), tz = zAxis(P.tip);
    cylinder(list, flange, tip, 0.35 * R, COLOURS.torch, 10);
    line(list, tip, add(tip, scale(tz, D.arm.stickout)), COLOURS.torch, 2);
    // Table: pedestal to the floor, joint housings and links, face plate.
    const Tb = P.table[0], bo = origin(Tb);
    if (bo[2] > floorZ + 1) {
      box(list, mat([[1, 0, 0, bo[0]], [0, 1, 0, bo[1]], [0, 0, 1, (bo[2] + floorZ) / 2 - R],
                     [0, 0, 0, 1]]), [5 * R, 5 * R, Math.max(bo[2] - floorZ - 2 * R, 1)],
          COLOURS.table);
    }
    for (let j = 0; j < tableDH.length; j++) {
      const T = P.table[j], p0 = origin(T), z = zAxis(T);
      const pm = add(p0, scale(z, tableDH[j][2])), p1 = origin(P.table[j + 1]);
      if (D.table.free.indexOf(j + 1) >= 0) {
        cylinder(list, add(p0, scale(z, -R)), add(p0, scale(z, R)), 1.4 * R, COLOURS.table);
      }
      cylinder(list, p0, pm, 0.8 * R, COLOURS.table);
      cylinder(list, pm, p1, 0.8 * R, COLOURS.table);
    }
    const top = P.table[tableDH.length], to = origin(top), topz = zAxis(top);
    cylinder(list, add(to, scale(topz, -0.5 * R)), to, 3 * R, COLOURS.table, 20);
    // The bodies of the clearance check, those of a pair too close here in magenta.
    const hot = new Set();
    for (const r of closeAt(P.s)) { hot.add(r.pair[0]); hot.add(r.pair[1]); }
    if (showBodies.checked) {
      for (const body of bodyList) { drawBody(list, frameOf(P, body.frame), body, hot.has(body.name)); }
    }
    // Part: its mesh (translucent), or without one the surface strip along the seam; the
    // seam (welded part darker).
    const Tp = P.part, cur = P.k + P.f;
    if (partMesh) {
      mesh(list, Tp, partMesh, D.bodies.part.f, hot.has("part") ? COLOURS.close : COLOURS.mesh,
           hot.has("part") ? 0.6 : 0.45);
    }
    for (let k = 0; k + 1 < ribbon.length; k++) {
      const a = ribbon[k], b = ribbon[k + 1];
      if (!partMesh) {
        list.push({ pts: [apply(Tp, a[0]), apply(Tp, a[1]), apply(Tp, b[1]), apply(Tp, b[0])],
                    colour: COLOURS.part, twoSided: true });
      }
      const lift = (p, n) => apply(Tp, add(p, scale(n, 0.05 * R)));
      line(list, lift(seamP[k], seamN[k]), lift(seamP[k + 1], seamN[k + 1]),
           k < cur ? COLOURS.done : COLOURS.seam, 3, true);
    }
    // The torch path (world frame): where the tip travels during the whole weld.
    // Magenta and wider where the clearance is too small.
    for (let k = 0; k + 1 < D.torch_path.length; k++) {
      const close = closeAt(F.s[k]).length > 0 && closeAt(F.s[k + 1]).length > 0;
      line(list, D.torch_path[k], D.torch_path[k + 1], close ? COLOURS.close : COLOURS.path,
           close ? 3.5 : 1.5);
    }
    return list;
  }

  // ---- camera and drawing ------------------------------------------------------------
  const canvas = document.getElementById("scene"), ctx = canvas.getContext("2d");
  const pts = [].concat(D.torch_path, D.weld_path, [origin(trackOrigin), origin(tableBase)]);
  for (const lim of D.track.limits) { pts.push(add(origin(trackOrigin), scale(trackAxis, lim))); }
  const lo3 = [0, 1, 2].map((i) => Math.min.apply(null, pts.map((p) => p[i])));
  const hi3 = [0, 1, 2].map((i) => Math.max.apply(null, pts.map((p) => p[i])));
  const floorZ = Math.min(0, lo3[2]);
  const target = scale(add(lo3, hi3), 0.5);
  target[2] = (floorZ + hi3[2]) / 2;
  const radius = Math.max(norm(sub(hi3, lo3)) / 2, 4 * R, reach / 2);
  const cam = { az: -2.3, el: 0.5, dist: 2.1 * radius };

  function camera() {
    const ce = Math.cos(cam.el);
    const eye = add(target, scale([ce * Math.cos(cam.az), ce * Math.sin(cam.az), Math.sin(cam.el)], cam.dist));
    const fwd = unit(sub(target, eye)), right = unit(cross(fwd, [0, 0, 1])), up = cross(right, fwd);
    return { eye: eye, fwd: fwd, right: right, up: up, f: 0.9 * Math.min(canvas.width, canvas.height) };
  }
  function project(c, p) {
    const v = sub(p, c.eye), z = dot(v, c.fwd);
    if (z < 1) { return null; }
    return [canvas.width / 2 + c.f * dot(v, c.right) / z, canvas.height / 2 - c.f * dot(v, c.up) / z, z];
  }
  function rgb(col, k) {
    return "rgb(" + col.map((v) => Math.round(Math.min(255, v * k))).join(",") + ")";
  }
  function drawFloor(c) {
    const step = Math.pow(10, Math.floor(Math.log10(radius))) / 2, n = Math.ceil(1.1 * radius / step);
    ctx.strokeStyle = "#dedede"; ctx.lineWidth = 1;
    for (let i = -n; i <= n; i++) {
      for (const [a, b] of [[[target[0] + i * step, target[1] - n * step], [target[0] + i * step, target[1] + n * step]],
                            [[target[0] - n * step, target[1] + i * step], [target[0] + n * step, target[1] + i * step]]]) {
        const pa = project(c, [a[0], a[1], floorZ]), pb = project(c, [b[0], b[1], floorZ]);
        if (pa && pb) { ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); ctx.stroke(); }
      }
    }
  }
  function draw(P) {
    const c = camera(), light = unit(add(scale(c.fwd, -1), add(scale(c.up, 0.6), scale(c.right, -0.3))));
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, canvas.width, canvas.height);
    drawFloor(c);
    const items = [];
    for (const prim of buildScene(P)) {
      const world = prim.line || prim.pts, scr = [];
      let depth = 0, ok = true;
      for (const p of world) { const s = project(c, p); if (!s) { ok = false; break; } scr.push(s); depth += s[2]; }
      if (!ok) { continue; }
      depth /= scr.length;
      if (prim.line) { items.push({ prim: prim, scr: scr, depth: depth - 0.02 * R }); continue; }
      let n = unit(cross(sub(world[1], world[0]), sub(world[2], world[0])));
      const toEye = sub(c.eye, world[0]);
      if (dot(n, toEye) < 0) { if (!prim.twoSided) { continue; } n = scale(n, -1); }
      if (!isFinite(n[0])) { continue; }  // a degenerate face
      items.push({ prim: prim, scr: scr, depth: depth, shade: 0.45 + 0.55 * Math.max(0, dot(n, light)) });
    }
    items.sort((a, b) => b.depth - a.depth);
    for (const it of items) {
      ctx.beginPath();
      ctx.moveTo(it.scr[0][0], it.scr[0][1]);
      for (let i = 1; i < it.scr.length; i++) { ctx.lineTo(it.scr[i][0], it.scr[i][1]); }
      if (it.prim.line) {
        ctx.strokeStyle = rgb(it.prim.colour, 1); ctx.lineWidth = it.prim.width; ctx.stroke();
      } else {
        ctx.globalAlpha = it.prim.alpha || 1;
        ctx.closePath(); ctx.fillStyle = rgb(it.prim.colour, it.shade); ctx.fill();
        if (!it.prim.thin) {
          ctx.strokeStyle = rgb(it.prim.colour, it.shade * 0.97); ctx.lineWidth = 0.5; ctx.stroke();
        }
        ctx.globalAlpha = 1;
      }
    }
    ctx.fillStyle = "#b00"; ctx.font = "14px sans-serif";
    let row = 22;
    if (!P.reachable) { ctx.fillText("out of reach at this sample", 12, row); row += 18; }
    const close = closeAt(P.s);
    for (const r of close) {
      ctx.fillStyle = "#c0008c";
      ctx.fillText("too close: " + r.pair[0] + " \u2013 " + r.pair[1] + ", " +
                   r.min_distance.toFixed(1) + " mm at s = " + r.s_min.toFixed(1) + " (margin " +
                   CL.margin + " mm; s " + r.s[0].toFixed(1) + " to " + r.s[1].toFixed(1) + ")",
                   12, row);
      row += 18;
    }
    document.body.dataset.tooClose = close.map((r) => r.pair.join("-")).join(",");
  }

  // ---- joint plots -----------------------------------------------------------------------
  const side = document.getElementById("side"), plots = [];
  const series0 = D.plots.slice();
  if (F.clearance) {
    series0.unshift({ name: "clearance", unit: "mm", values: F.clearance,
                      margin: CL ? CL.margin : null });
  }
  for (const series of series0) {
    const cv = document.createElement("canvas");
    cv.width = 330; cv.height = 58; cv.className = "plot";
    side.appendChild(cv);
    const extra = series.margin !== undefined && series.margin !== null ? [series.margin] : [];
    const lo = Math.min.apply(null, series.values.concat(extra));
    const hi = Math.max.apply(null, series.values.concat(extra));
    plots.push({ cv: cv, s: series, lo: lo, hi: hi > lo ? hi : lo + 1 });
  }
  const sEnd = F.s[nFrames - 1], sStart = F.s[0];
  function drawPlots(s, P) {
    for (const pl of plots) {
      const g = pl.cv.getContext("2d"), w = pl.cv.width, h = pl.cv.height, left = 4, right = w - 4;
      const X = (v) => left + (right - left) * (v - sStart) / ((sEnd - sStart) || 1);
      const Y = (v) => h - 6 - (h - 20) * (v - pl.lo) / (pl.hi - pl.lo);
      g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
      g.fillStyle = "rgba(230, 0, 140, 0.18)";
      for (const r of tooClose) { g.fillRect(X(r.s[0]) - 0.5, 12, Math.max(X(r.s[1]) - X(r.s[0]), 0) + 1, h - 12); }
      if (pl.s.margin !== undefined && pl.s.margin !== null) {
        g.strokeStyle = "#c0008c"; g.setLineDash([4, 3]); g.beginPath();
        g.moveTo(left, Y(pl.s.margin)); g.lineTo(right, Y(pl.s.margin)); g.stroke(); g.setLineDash([]);
      }
      g.strokeStyle = "#1f5fa8"; g.lineWidth = 1.3; g.beginPath();
      pl.s.values.forEach((v, k) => { if (k === 0) { g.moveTo(X(F.s[k]), Y(v)); } else { g.lineTo(X(F.s[k]), Y(v)); } });
      g.stroke();
      const value = lerpRow(pl.s.values, P.k, P.f);
      g.strokeStyle = "#d22"; g.beginPath(); g.moveTo(X(s), 12); g.lineTo(X(s), h); g.stroke();
      g.fillStyle = "#222"; g.font = "11px sans-serif";
      g.fillText(pl.s.name + " = " + value.toFixed(3) + " " + pl.s.unit + "   [" + pl.lo.toFixed(1) +
                 ", " + pl.hi.toFixed(1) + "]", 6, 11);
    }
  }

  // ---- controls --------------------------------------------------------------------------
  const slider = document.getElementById("s"), readout = document.getElementById("readout");
  showBodies.addEventListener("change", () => { render(); });
  const playButton = document.getElementById("play");
  slider.min = String(sStart); slider.max = String(sEnd);
  document.getElementById("title").textContent = D.title + " (" + D.samples + " samples, " + nFrames + " frames)";
  let current = sStart, playing = false, last = null;
  function render() {
    const P = pose(current);
    draw(P);
    drawPlots(current, P);
    const t = lerpRow(F.t, P.k, P.f);
    readout.textContent = "s = " + current.toFixed(1) + " mm, t = " + t.toFixed(2) + " s, track = " +
      P.d.toFixed(1) + " mm" + (F.clearance ? ", clearance = " +
      lerpRow(F.clearance, P.k, P.f).toFixed(1) + " mm" : "");
    slider.value = String(current);
    document.body.dataset.s = current.toFixed(3);
  }
  slider.addEventListener("input", () => { current = parseFloat(slider.value); render(); });
  // Played on a timer with the page clock (not on animation frames, which a headless or
  // hidden page may deliver rarely or with repeated timestamps): the whole seam in 15 s.
  function tick() {
    if (!playing) { return; }
    const now = performance.now();
    current += (now - last) / 1000 * (sEnd - sStart) / 15;
    last = now;
    if (current >= sEnd) { current = sEnd; playing = false; playButton.textContent = "Play"; }
    render();
    if (playing) { setTimeout(tick, 16); }
  }
  playButton.addEventListener("click", () => {
    playing = !playing;
    playButton.textContent = playing ? "Pause" : "Play";
    if (playing) {
      if (current >= sEnd) { current = sStart; }
      last = performance.now();
      setTimeout(tick, 16);
    }
  });
  let drag = null;
  canvas.addEventListener("mousedown", (e) => { drag = [e.clientX, e.clientY]; });
  window.addEventListener("mouseup", () => { drag = null; });
  window.addEventListener("mousemove", (e) => {
    if (!drag) { return; }
    cam.az -= (e.clientX - drag[0]) * 0.008;
    cam.el = Math.max(-1.5, Math.min(1.5, cam.el + (e.clientY - drag[1]) * 0.008));
    drag = [e.clientX, e.clientY];
    render();
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    cam.dist *= Math.exp(e.deltaY * 0.001);
    render();
  }, { passive: false });

  // The address may choose the start: view.html#s=500 (mm), view.html#play.
  const hash = new URLSearchParams(window.location.hash.slice(1));
  if (hash.has("s") && isFinite(parseFloat(hash.get("s")))) {
    current = Math.max(sStart, Math.min(sEnd, parseFloat(hash.get("s"))));
  }
  render();
  document.body.dataset.rendered = "1";
  if (hash.has("play")) { playButton.click(); }
})();
