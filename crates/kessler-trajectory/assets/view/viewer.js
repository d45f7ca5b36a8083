// kessler view: the page's own script. It reads the data block that kessler wrote
// (crates/kessler-eval/src/view.rs) and draws it with three.js (global THREE).
//
// Positions: a body (candidate, parking orbit, depot) is a two-body step from its nearest
// sample; the chaser on a leg is a two-body step from the state just after the leg's first
// burn, the arc kessler flew; between legs it is with the body it reached. Scene units are
// Earth radii, TEME (x, y, z) drawn as three.js (x, z, -y) so that the pole points up.
// A fleet's page (data.kind === 'fleet'): the targets move on their secular-J2 mean elements,
// a spacecraft on a leg is a two-body step from the nearest of its flown (Kepler + J2)
// samples, and between missions no spacecraft is drawn.
(function () {
  'use strict';
  const errors = [];
  window.addEventListener('error', (e) => errors.push(String(e.message || e)));

  const data = JSON.parse(document.getElementById('kessler-data').textContent);
  const MU = data.mu_km3_s2;
  const RE = data.earth_radius_km;
  const EARTH_RATE = 7.292115146706979e-5; // rad/s
  const STEP = data.step_s;
  const NSAMPLES = data.samples;
  const CHASER = '#ff3b3b';
  const PALETTE = ['#5ad1ff', '#7dff9a', '#ff7ad9', '#c7a6ff', '#ffd27a', '#7af0e0', '#ff9e7a', '#a6c8ff'];

  // ---------------------------------------------------------------- two-body motion
  function stumpff(z) {
    if (z > 1e-6) {
      const s = Math.sqrt(z);
      return [(1 - Math.cos(s)) / z, (s - Math.sin(s)) / (s * s * s)];
    }
    if (z < -1e-6) {
      const s = Math.sqrt(-z);
      return [(Math.cosh(s) - 1) / -z, (Math.sinh(s) - s) / (s * s * s)];
    }
    return [0.5 - z / 24, 1 / 6 - z / 120];
  }

  // The state [x, y, z, vx, vy, vz] (km, km/s) after dt seconds of two-body motion
  // (universal variables, Newton on the universal anomaly).
  function kepler(s, dt) {
    if (dt === 0) return s.slice(0, 6);
    const r0 = Math.hypot(s[0], s[1], s[2]);
    const v0 = Math.hypot(s[3], s[4], s[5]);
    const vr0 = (s[0] * s[3] + s[1] * s[4] + s[2] * s[5]) / r0;
    const alpha = 2 / r0 - (v0 * v0) / MU;
    const sq = Math.sqrt(MU);
    let chi = alpha > 0 ? sq * alpha * dt : sq * dt / r0;
    let c = 0.5, sv = 1 / 6;
    for (let i = 0; i < 60; i++) {
      const z = alpha * chi * chi;
      [c, sv] = stumpff(z);
      const f = (r0 * vr0 / sq) * chi * chi * c + (1 - alpha * r0) * chi * chi * chi * sv + r0 * chi - sq * dt;
      const df = (r0 * vr0 / sq) * chi * (1 - z * sv) + (1 - alpha * r0) * chi * chi * c + r0;
      const step = f / df;
      chi -= step;
      if (Math.abs(step) < 1e-10 * Math.max(1, Math.abs(chi))) break;
    }
    const z = alpha * chi * chi;
    [c, sv] = stumpff(z);
    const f = 1 - (chi * chi / r0) * c;
    const g = dt - (chi * chi * chi / sq) * sv;
    const r = [f * s[0] + g * s[3], f * s[1] + g * s[4], f * s[2] + g * s[5]];
    const rn = Math.hypot(r[0], r[1], r[2]);
    const fd = (sq / (rn * r0)) * (z * chi * sv - chi);
    const gd = 1 - (chi * chi / rn) * c;
    return [r[0], r[1], r[2], fd * s[0] + gd * s[3], fd * s[1] + gd * s[4], fd * s[2] + gd * s[5]];
  }

  const FLEET = data.kind === 'fleet';

  // Kepler's equation, then the state of elements (a km, e, i, Ω, ω, M rad).
  function elementsState(a, e, i, raan, argp, m) {
    let E = e < 0.8 ? m : Math.PI;
    for (let k = 0; k < 50; k++) {
      const d = (E - e * Math.sin(E) - m) / (1 - e * Math.cos(E));
      E -= d;
      if (Math.abs(d) < 1e-13) break;
    }
    const nu = 2 * Math.atan2(Math.sqrt(1 + e) * Math.sin(E / 2), Math.sqrt(1 - e) * Math.cos(E / 2));
    const p = a * (1 - e * e);
    const r = p / (1 + e * Math.cos(nu));
    const h = Math.sqrt(MU / p);
    const px = r * Math.cos(nu), py = r * Math.sin(nu);
    const vx = -h * Math.sin(nu), vy = h * (e + Math.cos(nu));
    const cO = Math.cos(raan), sO = Math.sin(raan), cw = Math.cos(argp), sw = Math.sin(argp), ci = Math.cos(i), si = Math.sin(i);
    const R = [
      [cO * cw - sO * sw * ci, -cO * sw - sO * cw * ci],
      [sO * cw + cO * sw * ci, -sO * sw + cO * cw * ci],
      [sw * si, cw * si],
    ];
    return [
      R[0][0] * px + R[0][1] * py, R[1][0] * px + R[1][1] * py, R[2][0] * px + R[2][1] * py,
      R[0][0] * vx + R[0][1] * vy, R[1][0] * vx + R[1][1] * vy, R[2][0] * vx + R[2][1] * vy,
    ];
  }

  // A fleet target: its mean elements at t0 moved by their secular J2 rates (GTOC9's model).
  function secularState(el, t) {
    return elementsState(el.a_km, el.e, el.i_rad, el.raan_rad + el.raan_dot_rad_s * t, el.argp_rad + el.argp_dot_rad_s * t, el.m_rad + el.n_rad_s * t);
  }

  function trackState(track, t) {
    if (data.tracks[track].secular) return secularState(data.tracks[track].secular, t);
    const st = data.tracks[track].states;
    const k = Math.max(0, Math.min(st.length / 6 - 1, Math.round(t / STEP)));
    return kepler(st.slice(6 * k, 6 * k + 6), t - k * STEP);
  }

  // A body that decayed (its track ends early) is drawn nowhere from then on.
  const gone = (track, time) => data.tracks[track].decayed_s !== undefined && time >= data.tracks[track].decayed_s;

  function period(s) {
    const r = Math.hypot(s[0], s[1], s[2]);
    const v = Math.hypot(s[3], s[4], s[5]);
    const a = 1 / (2 / r - (v * v) / MU);
    return a > 0 ? 2 * Math.PI * Math.sqrt((a * a * a) / MU) : 0;
  }

  // ---------------------------------------------------------------- plans and time
  let planIndex = 0;
  let t = 0;
  let pinned = null; // track index shown in the info panel after a click
  let hovered = null;
  const plan = () => data.plans[planIndex];

  function segmentAt(p, time) {
    const segs = p.segments;
    let lo = 0, hi = segs.length - 1, found = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (segs[mid].start_s <= time) { found = mid; lo = mid + 1; } else { hi = mid - 1; }
    }
    if (found < 0) return null;
    const seg = segs[found];
    if (time > seg.end_s) return null; // past the last arrival
    return seg;
  }

  // A fleet's leg piece: a two-body step from its nearest flown sample.
  function sampledState(seg, time) {
    const n = seg.states.length / 6;
    const dt = n > 1 ? (seg.end_s - seg.start_s) / (n - 1) : 0;
    const k = dt > 0 ? Math.max(0, Math.min(n - 1, Math.round((time - seg.start_s) / dt))) : 0;
    return kepler(seg.states.slice(6 * k, 6 * k + 6), time - (seg.start_s + k * dt));
  }

  function chaserState(p, time) {
    const seg = segmentAt(p, time);
    if (seg === null && FLEET && time < p.end_s) return { state: null, kind: 'idle', leg: null, spacecraft: null };
    if (seg === null) return { state: trackState(p.final_track, time), kind: 'done', leg: null };
    if (FLEET) {
      const state = seg.states ? sampledState(seg, time) : trackState(seg.track, time);
      return { state, kind: seg.kind, leg: seg.leg, spacecraft: seg.spacecraft };
    }
    if (seg.kind === 'leg') {
      const leg = p.legs[seg.leg];
      if (time === seg.end_s && seg === p.segments[p.segments.length - 1]) {
        return { state: trackState(leg.to_track, time), kind: 'done', leg: seg.leg };
      }
      return { state: kepler(leg.depart_state, time - leg.depart_s), kind: 'leg', leg: seg.leg };
    }
    return { state: trackState(seg.track, time), kind: seg.kind, leg: seg.leg };
  }

  const utc = (s) => new Date(Date.parse(data.t0_utc) + s * 1000).toISOString().replace('.000Z', 'Z');
  const hours = (s) => (s / 3600).toFixed(2) + ' h';
  const fmt = (x, d) => (x === null || x === undefined ? '–' : Number(x).toFixed(d));

  // ---------------------------------------------------------------- the 3D scene
  const canvas = document.getElementById('gl');
  let renderer = null;
  try {
    renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    renderer = null;
  }
  if (!renderer || !renderer.getContext()) {
    renderer = null;
    document.getElementById('nogl').hidden = false;
  }
  const toScene = (s) => new THREE.Vector3(s[0] / RE, s[2] / RE, -s[1] / RE);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color('#05070f');
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 200);
  let maxR = 1.2;
  for (const tr of data.tracks) maxR = Math.max(maxR, Math.hypot(tr.states[0], tr.states[1], tr.states[2]) / RE);
  camera.position.set(0.9, 0.8, 1.6).normalize().multiplyScalar(3.4 * maxR);
  camera.lookAt(0, 0, 0);
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(5, 3, 4);
  scene.add(sun);

  const earth = new THREE.Group();
  earth.add(new THREE.Mesh(new THREE.SphereGeometry(1, 64, 32), new THREE.MeshPhongMaterial({ color: '#1c4f8c', shininess: 8 })));
  {
    const grid = [], prime = [];
    const R = 1.002;
    for (let lon = 0; lon < 360; lon += 30) {
      const target = lon === 0 ? prime : grid;
      for (let lat = -90; lat < 90; lat += 5) {
        for (const la of [lat, lat + 5]) {
          const a = (la * Math.PI) / 180, o = (lon * Math.PI) / 180;
          target.push(R * Math.cos(a) * Math.cos(o), R * Math.sin(a), -R * Math.cos(a) * Math.sin(o));
        }
      }
    }
    for (let lat = -60; lat <= 60; lat += 30) {
      for (let lon = 0; lon < 360; lon += 5) {
        for (const lo of [lon, lon + 5]) {
          const a = (lat * Math.PI) / 180, o = (lo * Math.PI) / 180;
          grid.push(R * Math.cos(a) * Math.cos(o), R * Math.sin(a), -R * Math.cos(a) * Math.sin(o));
        }
      }
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(grid, 3));
    earth.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: '#4f7fbf', transparent: true, opacity: 0.45 })));
    const pg = new THREE.BufferGeometry();
    pg.setAttribute('position', new THREE.Float32BufferAttribute(prime, 3));
    earth.add(new THREE.LineSegments(pg, new THREE.LineBasicMaterial({ color: '#ffe14d', transparent: true, opacity: 0.6 })));
  }
  scene.add(earth);

  // The candidates' orbits (osculating, redrawn as the samples move on) and their markers.
  const objectTracks = data.tracks.map((tr, i) => i).filter((i) => data.tracks[i].norad !== undefined);
  const ORBIT_POINTS = 128;
  const orbitLines = new Map();
  for (const i of objectTracks) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(ORBIT_POINTS * 3), 3));
    const line = new THREE.LineLoop(g, new THREE.LineBasicMaterial({ color: '#56607d', transparent: true, opacity: 0.5 }));
    orbitLines.set(i, line);
    scene.add(line);
  }
  const markerGeometry = new THREE.BufferGeometry();
  markerGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(objectTracks.length * 3), 3));
  markerGeometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(objectTracks.length * 3), 3));
  const markers = new THREE.Points(markerGeometry, new THREE.PointsMaterial({ size: 6, sizeAttenuation: false, vertexColors: true }));
  scene.add(markers);
  const chaserGeometry = new THREE.BufferGeometry();
  chaserGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3), 3));
  const chaser = new THREE.Points(chaserGeometry, new THREE.PointsMaterial({ size: 11, sizeAttenuation: false, color: CHASER, depthTest: false }));
  chaser.renderOrder = 2; // drawn last and over the Earth: the chaser is never hidden
  scene.add(chaser);

  let legLines = [];
  let orbitEpoch = -1;
  const visitColor = new Map(); // track index → colour, for the plan shown

  function buildPlan() {
    for (const l of legLines) { scene.remove(l); l.geometry.dispose(); }
    legLines = [];
    visitColor.clear();
    const p = plan();
    if (FLEET) {
      // Each target in its mission's colour.
      for (const seg of p.segments) if (seg.track !== null && !visitColor.has(seg.track)) visitColor.set(seg.track, PALETTE[seg.spacecraft % PALETTE.length]);
      linesOf = -1; // built for the spacecraft flying now, in render()
    }
    p.legs.forEach((leg, k) => {
      if (FLEET) return;
      if (!leg.refuel && !visitColor.has(leg.to_track)) visitColor.set(leg.to_track, PALETTE[visitColor.size % PALETTE.length]);
      const n = Math.max(32, Math.min(3000, Math.ceil(leg.tof_s / 60)));
      const pts = new Float32Array(3 * (n + 1));
      for (let j = 0; j <= n; j++) {
        const v = toScene(kepler(leg.depart_state, (leg.tof_s * j) / n));
        pts[3 * j] = v.x; pts[3 * j + 1] = v.y; pts[3 * j + 2] = v.z;
      }
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(pts, 3));
      const line = new THREE.Line(g, new THREE.LineBasicMaterial({ color: '#ff8c1a', transparent: true, opacity: 0.55 }));
      line.userData.leg = k;
      legLines.push(line);
      scene.add(line);
    });
    objectTracks.forEach((i, m) => {
      const c = new THREE.Color(visitColor.get(i) || '#8793b5');
      markerGeometry.attributes.color.setXYZ(m, c.r, c.g, c.b);
      const line = orbitLines.get(i);
      line.material.color.set(visitColor.get(i) || '#56607d');
      line.material.opacity = visitColor.has(i) ? 0.75 : 0.35;
    });
    markerGeometry.attributes.color.needsUpdate = true;
    orbitEpoch = -1;
  }

  // A fleet's legs are drawn for the spacecraft flying now only: years of drift orbits at
  // once would hide the Earth (and cost a software renderer seconds a frame).
  let linesOf = -1;
  function buildMissionLines(k) {
    for (const l of legLines) { scene.remove(l); l.geometry.dispose(); }
    legLines = [];
    linesOf = k;
    if (k === null || k < 0) return;
    for (const seg of plan().segments) {
      if (!seg.states || seg.spacecraft !== k) continue;
      // Each flown sample, stepped two-body towards the next: the piece as flown.
      const n = seg.states.length / 6, sub = 6;
      const dt = n > 1 ? (seg.end_s - seg.start_s) / (n - 1) : 0;
      const pts = new Float32Array(3 * ((n - 1) * sub + 1));
      let q = 0;
      for (let m = 0; m < n; m++) {
        const s0 = seg.states.slice(6 * m, 6 * m + 6);
        for (let j = 0; j < (m === n - 1 ? 1 : sub); j++) {
          const v = toScene(kepler(s0, (dt * j) / sub));
          pts[q++] = v.x; pts[q++] = v.y; pts[q++] = v.z;
        }
      }
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(pts, 3));
      const line = new THREE.Line(g, new THREE.LineBasicMaterial({ color: '#ff8c1a', transparent: true, opacity: 0.45 }));
      line.userData.leg = seg.leg;
      legLines.push(line);
      scene.add(line);
    }
  }

  function updateOrbits() {
    const k = Math.max(0, Math.min(NSAMPLES - 1, Math.round(t / STEP)));
    if (k === orbitEpoch) return;
    orbitEpoch = k;
    for (const i of objectTracks) {
      const attr = orbitLines.get(i).geometry.attributes.position;
      if (gone(i, k * STEP)) {
        attr.array.fill(0);
        attr.needsUpdate = true;
        orbitLines.get(i).geometry.computeBoundingSphere();
        continue;
      }
      const s = trackState(i, k * STEP);
      const T = period(s);
      for (let j = 0; j < ORBIT_POINTS; j++) {
        const v = toScene(kepler(s, (T * j) / ORBIT_POINTS));
        attr.setXYZ(j, v.x, v.y, v.z);
      }
      attr.needsUpdate = true;
      orbitLines.get(i).geometry.computeBoundingSphere();
    }
  }

  let controls = null;
  if (renderer && THREE.OrbitControls) {
    controls = new THREE.OrbitControls(camera, canvas);
    controls.addEventListener('change', () => render());
  }

  function resize() {
    const box = canvas.parentElement.getBoundingClientRect();
    if (renderer) {
      renderer.setPixelRatio(window.devicePixelRatio || 1);
      renderer.setSize(Math.max(1, box.width), Math.max(1, box.height), false);
    }
    camera.aspect = Math.max(1, box.width) / Math.max(1, box.height);
    camera.updateProjectionMatrix();
    for (const id of ['timeline', 'dv']) {
      const c = document.getElementById(id);
      c.width = Math.max(1, c.clientWidth * (window.devicePixelRatio || 1));
      c.height = Number(c.getAttribute('height')) * (window.devicePixelRatio || 1);
    }
    drawCharts();
    render();
  }

  let current = null;
  function render() {
    const p = plan();
    current = chaserState(p, t);
    if (FLEET && current.spacecraft !== null && current.spacecraft !== linesOf) buildMissionLines(current.spacecraft);
    updateOrbits();
    earth.rotation.y = data.gmst0_rad + EARTH_RATE * t;
    objectTracks.forEach((i, m) => {
      // A decayed body sits at the Earth's centre, hidden by the globe.
      const v = gone(i, t) ? new THREE.Vector3(0, 0, 0) : toScene(trackState(i, t));
      markerGeometry.attributes.position.setXYZ(m, v.x, v.y, v.z);
    });
    markerGeometry.attributes.position.needsUpdate = true;
    markerGeometry.computeBoundingSphere();
    chaser.visible = current.state !== null;
    const cv = current.state === null ? new THREE.Vector3(0, 0, 0) : toScene(current.state);
    chaserGeometry.attributes.position.setXYZ(0, cv.x, cv.y, cv.z);
    chaserGeometry.attributes.position.needsUpdate = true;
    chaserGeometry.computeBoundingSphere();
    for (const line of legLines) {
      const on = line.userData.leg === current.leg && current.kind === 'leg';
      line.material.color.set(on ? '#ffe14d' : '#ff8c1a');
      line.material.opacity = on ? 1 : 0.45;
    }
    if (renderer) renderer.render(scene, camera);
  }

  // ---------------------------------------------------------------- charts
  const COLORS = { service: '#9b6bff', wait: '#56607d', refuel: '#3fcf6f' };
  function chartX(c, time) { return 8 + ((c.width - 16) * time) / data.span_s; }
  function chartTime(c, x) { return Math.max(0, Math.min(data.span_s, ((x - 8) * data.span_s) / (c.width - 16))); }

  function drawTimeline() {
    const c = document.getElementById('timeline');
    const g = c.getContext('2d');
    const dpr = window.devicePixelRatio || 1;
    g.clearRect(0, 0, c.width, c.height);
    const p = plan();
    const y = 18 * dpr, h = 18 * dpr;
    p.legs.forEach((leg, k) => {
      if (FLEET) return;
      const wasRefuel = k > 0 && p.legs[k - 1].refuel;
      const parts = [
        [leg.previous_arrive_s, leg.ready_s, wasRefuel ? COLORS.refuel : COLORS.service],
        [leg.ready_s, leg.depart_s, COLORS.wait],
        [leg.depart_s, leg.arrive_s, leg.refuel ? COLORS.refuel : visitColor.get(leg.to_track) || '#ff8c1a'],
      ];
      for (const [a, b, col] of parts) {
        if (b <= a) continue;
        g.fillStyle = col;
        g.fillRect(chartX(c, a), y, Math.max(1, chartX(c, b) - chartX(c, a)), h);
      }
      if (current && current.leg === k && current.kind === 'leg') {
        g.strokeStyle = '#ffe14d'; g.lineWidth = 2 * dpr;
        g.strokeRect(chartX(c, leg.depart_s), y - 1, Math.max(2, chartX(c, leg.arrive_s) - chartX(c, leg.depart_s)), h + 2);
      }
    });
    g.fillStyle = '#dfe6f5';
    g.font = `${11 * dpr}px system-ui, sans-serif`;
    if (FLEET) {
      // The missions, one bar each from the first rendezvous to the end of the last stay.
      for (const m of p.missions) {
        const x0 = chartX(c, m.start_s), x1 = chartX(c, m.end_s);
        g.fillStyle = PALETTE[(m.mission - 1) % PALETTE.length];
        g.globalAlpha = current && current.spacecraft === m.mission - 1 ? 1 : 0.55;
        g.fillRect(x0, y, Math.max(2, x1 - x0), h);
        g.globalAlpha = 1;
        g.fillStyle = '#05070f';
        if (x1 - x0 > 14 * dpr) g.fillText(String(m.mission), x0 + 2 * dpr, y + 13 * dpr);
      }
      g.fillStyle = '#dfe6f5';
      g.fillText(`missions — ${p.missions.length} spacecraft, one after another (click to go there)`, 8, 12 * dpr);
    } else g.fillText('timeline — service, wait, flight (coloured by target), refuel', 8, 12 * dpr);
    // Ticks in hours for a plan of up to two days, in days beyond.
    const unit = data.span_s <= 2 * 86400 ? 3600 : data.span_s <= 60 * 86400 ? 86400 : 365.25 * 86400;
    const every = Math.max(1, Math.ceil(data.span_s / unit / 12));
    for (let k = 0; k * unit <= data.span_s; k += every) {
      const x = chartX(c, k * unit);
      g.fillStyle = '#8a96b3';
      g.fillRect(x, y + h + 2 * dpr, 1, 4 * dpr);
      g.fillText(`${k} ${unit === 3600 ? 'h' : unit === 86400 ? 'd' : 'y'}`, x + 2, y + h + 14 * dpr);
    }
    cursor(c, g);
  }

  function drawDv() {
    const c = document.getElementById('dv');
    const g = c.getContext('2d');
    const dpr = window.devicePixelRatio || 1;
    g.clearRect(0, 0, c.width, c.height);
    const p = plan();
    const budget = data.dv_budget_km_s;
    // Δv since the last refuel, burn by burn: the figure the budget limits.
    const steps = [[0, 0]];
    let since = 0;
    let mission = 0;
    for (const leg of p.legs) {
      // A fleet's Δv is its mission's: each launch starts from nothing.
      if (FLEET && leg.mission !== mission) { mission = leg.mission; since = 0; steps.push([leg.previous_arrive_s, 0]); }
      since += leg.dv_depart_km_s; steps.push([leg.depart_s, since]);
      // A fleet's transfer has deep-space manoeuvres: all of it is spent by the rendezvous.
      since += FLEET ? leg.dv_km_s - leg.dv_depart_km_s : leg.dv_arrive_km_s;
      steps.push([leg.arrive_s, since]);
      if (leg.refuel) { since = 0; steps.push([leg.arrive_s, 0]); }
    }
    const top = Math.max(budget || 0, ...steps.map((s) => s[1]), 1e-3) * 1.12;
    const y0 = c.height - 16 * dpr, y1 = 16 * dpr;
    const Y = (v) => y0 - ((y0 - y1) * v) / top;
    g.strokeStyle = '#3a4670'; g.lineWidth = 1;
    g.beginPath(); g.moveTo(8, y0); g.lineTo(c.width - 8, y0); g.stroke();
    if (budget !== null) {
      g.setLineDash([6 * dpr, 4 * dpr]); g.strokeStyle = '#ff5a5a';
      g.beginPath(); g.moveTo(8, Y(budget)); g.lineTo(c.width - 8, Y(budget)); g.stroke();
      g.setLineDash([]);
    }
    g.strokeStyle = '#ff8c1a'; g.lineWidth = 2 * dpr;
    g.beginPath();
    let last = 0;
    steps.forEach(([time, v], i) => {
      const x = chartX(c, time);
      if (i === 0) g.moveTo(x, Y(v)); else { g.lineTo(x, Y(last)); g.lineTo(x, Y(v)); }
      last = v;
    });
    g.lineTo(chartX(c, data.span_s), Y(last));
    g.stroke();
    let now = 0;
    for (const [time, v] of steps) if (time <= t) now = v;
    g.fillStyle = '#dfe6f5';
    g.font = `${11 * dpr}px system-ui, sans-serif`;
    const b = budget === null ? 'no budget' : `budget ${budget.toFixed(3)} km/s (dashed)`;
    if (FLEET) g.fillText(`Δv of this mission: ${now.toFixed(3)} km/s — total ${p.total_dv_km_s.toFixed(3)} km/s over ${p.missions.length} missions`, 8, 12 * dpr);
    else g.fillText(`Δv since the last refuel: ${now.toFixed(3)} km/s — ${b}; total ${p.total_dv_km_s.toFixed(3)} km/s`, 8, 12 * dpr);
    cursor(c, g);
  }

  function cursor(c, g) {
    const x = chartX(c, t);
    g.fillStyle = '#ffffff';
    g.fillRect(x - 1, 0, 2, c.height);
  }

  function drawCharts() { drawTimeline(); drawDv(); }

  // ---------------------------------------------------------------- panels
  function rows(pairs) {
    return '<table>' + pairs.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join('') + '</table>';
  }

  function showSummary() {
    const p = plan();
    if (FLEET) {
      document.getElementById('summary').innerHTML = `<h2>${escapeHtml(p.planner)}</h2>` + rows([
        ['objective', data.objective],
        ['removed', `${p.visits} of ${data.candidates} targets`],
        ['missions', String(p.missions.length)],
        ['cost', p.cost_meur === null ? '– (a mission needs more propellant than it carries)' : `${p.cost_meur.toFixed(3)} MEUR`],
        ['Δv', `${p.total_dv_km_s.toFixed(4)} km/s`],
        ['last stay ends', p.end_utc],
      ]);
      return;
    }
    const budget = data.dv_budget_km_s === null ? '' : ` of ${data.dv_budget_km_s.toFixed(3)}`;
    document.getElementById('summary').innerHTML = `<h2>${escapeHtml(p.planner)}</h2>` + rows([
      ['objective', data.objective],
      ['visits', `${p.visits} of ${data.candidates}`],
      ['Δv', `${p.total_dv_km_s.toFixed(4)}${budget} km/s`],
      ['last arrival', `${p.end_utc} (${hours(p.end_s)})`],
      ['refuels', String(p.refuels)],
    ]);
  }

  function showLeg() {
    const p = plan();
    const el = document.getElementById('leg');
    if (!current) return;
    if (FLEET) { showFleetLeg(p, el); return; }
    if (current.leg === null) {
      el.innerHTML = '<h2>Before the first burn</h2><p>In the parking orbit.</p>';
      return;
    }
    const leg = p.legs[current.leg];
    const what = { leg: `flying leg ${current.leg + 1} of ${p.legs.length}`, coast: `with ${leg.to} after leg ${current.leg + 1}`, parking: 'in the parking orbit', done: `at ${leg.to}: the plan is flown` }[current.kind];
    const shown = current.kind === 'leg' ? leg : (p.legs[current.leg + 1] || leg);
    el.innerHTML = `<h2>${what}</h2>` + rows([
      ['leg', `${p.legs.indexOf(shown) + 1}: ${shown.from} → ${shown.to}`],
      ['departs', shown.depart_utc],
      ['arrives', shown.arrive_utc],
      ['waits', hours(shown.wait_s)],
      ['flight', `${hours(shown.tof_s)}, ${shown.revs} rev`],
      ['Δv', `${shown.dv_km_s.toFixed(4)} km/s (${shown.dv_depart_km_s.toFixed(4)} + ${shown.dv_arrive_km_s.toFixed(4)})`],
    ]);
  }

  function showFleetLeg(p, el) {
    if (current.kind === 'idle') {
      el.innerHTML = '<h2>Between missions</h2><p>No spacecraft flies now.</p>';
      return;
    }
    const m = current.spacecraft === undefined || current.spacecraft === null ? null : p.missions[current.spacecraft];
    const head = m ? `mission ${m.mission}: ${m.targets.length} targets, ${fmt(m.dv_km_s, 4)} km/s, m0 ${fmt(m.m0_kg, 1)} kg, ${fmt(m.cost_meur, 3)} MEUR` : '';
    if (current.leg === null || (current.kind !== 'leg' && p.legs[current.leg] && p.legs[current.leg].mission !== current.spacecraft)) {
      el.innerHTML = `<h2>${escapeHtml(head)}</h2><p>At its first target, where the launch put it.</p>`;
      return;
    }
    const leg = p.legs[current.leg];
    const what = current.kind === 'leg' ? `flying transfer ${current.leg + 1}` : `with ${leg.to} after transfer ${current.leg + 1}`;
    el.innerHTML = `<h2>${escapeHtml(head)}</h2><p>${escapeHtml(what)}</p>` + rows([
      ['transfer', `${leg.from} → ${leg.to}`],
      ['departs', leg.depart_utc],
      ['arrives', leg.arrive_utc],
      ['flight', `${(leg.tof_s / 86400).toFixed(2)} d, ${leg.impulses} impulses`],
      ['Δv', `${leg.dv_km_s.toFixed(4)} km/s`],
    ]);
  }

  function escapeHtml(s) {
    return String(s).replace(/[&<>"]/g, (ch) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[ch]);
  }

  function objectInfo(track) {
    const tr = data.tracks[track];
    const el = tr.elements || {};
    const p = plan();
    const k = p.legs.findIndex((l) => l.to_track === track);
    let leg = k < 0 ? 'not visited by this plan' : `leg ${k + 1}: arrives ${p.legs[k].arrive_utc}`;
    if (FLEET) {
      const m = p.missions.find((q) => q.targets.includes(tr.id));
      leg = m ? `removed by mission ${m.mission}` + (k < 0 ? ' (its first target)' : `: arrives ${p.legs[k].arrive_utc}`) : 'not removed by this plan';
    }
    const who = FLEET ? `target ${tr.norad}` : `NORAD ${tr.norad}`;
    return { title: `${who}${tr.name ? ' — ' + tr.name : ''}`, pairs: [
      ['a', `${fmt(el.a_km, 1)} km`], ['e', fmt(el.e, 5)], ['i', `${fmt(el.i_deg, 3)}°`],
      ['RAAN', `${fmt(el.raan_deg, 3)}°`], ['ω', `${fmt(el.argp_deg, 3)}°`],
      ['perigee / apogee', `${fmt(el.perigee_alt_km, 0)} / ${fmt(el.apogee_alt_km, 0)} km alt`],
      ['weight', fmt(tr.weight, 3)], ['plan', leg]], leg };
  }

  function showObject(track) {
    const el = document.getElementById('object');
    if (track === null) {
      el.innerHTML = '<p class="hint">Hover over an object for its elements; click to keep them.</p>';
      return;
    }
    const info = objectInfo(track);
    el.innerHTML = `<h2>${escapeHtml(info.title)}</h2><p class="hint">elements at t0 (osculating, TEME)</p>` + rows(info.pairs);
  }

  function refresh() {
    render();
    drawCharts();
    showLeg();
    document.getElementById('clock').textContent = `${utc(t)}  (t0 + ${hours(t)})`;
    const slider = document.getElementById('time');
    if (Number(slider.value) !== t) slider.value = String(t);
  }

  function setTime(time) {
    t = Math.max(0, Math.min(data.span_s, Number(time)));
    refresh();
    return t;
  }

  function selectPlan(i) {
    planIndex = Math.max(0, Math.min(data.plans.length - 1, i | 0));
    document.getElementById('plan').value = String(planIndex);
    buildPlan();
    showSummary();
    showObject(pinned);
    refresh();
  }

  // ---------------------------------------------------------------- interaction
  const slider = document.getElementById('time');
  slider.max = String(data.span_s);
  slider.step = 'any';
  slider.addEventListener('input', () => setTime(Number(slider.value)));
  const select = document.getElementById('plan');
  data.plans.forEach((p, i) => {
    const o = document.createElement('option');
    o.value = String(i);
    o.textContent = FLEET
      ? `${p.planner} — ${p.visits} removed, ${p.missions.length} missions, ${p.cost_meur === null ? '–' : p.cost_meur.toFixed(1)} MEUR`
      : `${p.planner} — ${p.visits} visits, ${p.total_dv_km_s.toFixed(3)} km/s, ${hours(p.end_s)}`;
    select.appendChild(o);
  });
  select.addEventListener('change', () => selectPlan(Number(select.value)));

  if (FLEET) {
    // A campaign spans years: faster speeds, a day a second to begin with.
    const speed = document.getElementById('speed');
    for (const [v, label] of [[864000, '10 days / s'], [2592000, '30 days / s']]) {
      const o = document.createElement('option');
      o.value = String(v);
      o.textContent = label;
      speed.appendChild(o);
    }
    speed.value = '86400';
  }

  let playing = false, lastFrame = null;
  const playButton = document.getElementById('play');
  function frame(now) {
    if (!playing) return;
    if (lastFrame !== null) {
      const speed = Number(document.getElementById('speed').value);
      setTime(t + ((now - lastFrame) / 1000) * speed);
      if (t >= data.span_s) { setPlaying(false); return; }
    }
    lastFrame = now;
    requestAnimationFrame(frame);
  }
  function setPlaying(on) {
    playing = on;
    playButton.textContent = on ? 'Pause' : 'Play';
    lastFrame = null;
    if (on) {
      if (t >= data.span_s) setTime(0);
      requestAnimationFrame(frame);
    }
  }
  playButton.addEventListener('click', () => setPlaying(!playing));

  for (const id of ['timeline', 'dv']) {
    const c = document.getElementById(id);
    c.addEventListener('click', (e) => {
      const box = c.getBoundingClientRect();
      setTime(chartTime(c, (e.clientX - box.left) * (c.width / box.width)));
    });
  }

  const raycaster = new THREE.Raycaster();
  raycaster.params.Points.threshold = 0.03;
  const tooltip = document.getElementById('tooltip');
  function pick(e) {
    const box = canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((e.clientX - box.left) / box.width) * 2 - 1, -((e.clientY - box.top) / box.height) * 2 + 1);
    raycaster.setFromCamera(ndc, camera);
    const hits = raycaster.intersectObject(markers);
    return hits.length ? objectTracks[hits[0].index] : null;
  }
  canvas.addEventListener('mousemove', (e) => {
    const track = pick(e);
    if (track === hovered) return;
    hovered = track;
    if (track === null) { tooltip.hidden = true; showObject(pinned); return; }
    const info = objectInfo(track);
    const box = canvas.getBoundingClientRect();
    tooltip.textContent = `${info.title}\n${info.leg}`;
    tooltip.style.left = `${e.clientX - box.left + 12}px`;
    tooltip.style.top = `${e.clientY - box.top + 12}px`;
    tooltip.hidden = false;
    showObject(track);
  });
  canvas.addEventListener('click', (e) => { pinned = pick(e); showObject(pinned); });
  window.addEventListener('resize', resize);

  // ---------------------------------------------------------------- what tests read
  window.kesslerView = {
    errors,
    ready: false,
    spanS: data.span_s,
    planners: data.plans.map((p) => p.planner),
    setTime,
    time: () => t,
    selectPlan,
    plan: () => planIndex,
    // The chaser as drawn: TEME km, the segment it is in and its leg (0-based).
    chaser: () => ({ t_s: t, position_km: current.state === null ? null : current.state.slice(0, 3), velocity_km_s: current.state === null ? null : current.state.slice(3, 6), kind: current.kind, leg: current.leg, spacecraft: current.spacecraft === undefined ? 0 : current.spacecraft }),
    // A fleet's missions (empty for a tour): number, targets, span, Δv, m0, cost.
    missions: () => plan().missions || [],
    // The candidates where they are drawn now: NORAD id and TEME position, km.
    objects: () => objectTracks.map((i) => ({ norad: data.tracks[i].norad, position_km: trackState(i, t).slice(0, 3) })),
    tooltip: () => (tooltip.hidden ? null : tooltip.textContent),
    // Where a TEME position (km) lands on the canvas, in CSS pixels from its top left.
    screenOf: (pos) => {
      const v = toScene(pos).project(camera);
      const box = canvas.getBoundingClientRect();
      return [((v.x + 1) / 2) * box.width, ((1 - v.y) / 2) * box.height];
    },
    // How much of the 3D canvas differs from the background (0 when nothing was drawn).
    canvasStats: () => {
      if (!renderer) return { webgl: false, width: 0, height: 0, lit: 0 };
      const gl = renderer.getContext();
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const px = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
      let lit = 0;
      for (let i = 0; i < px.length; i += 4) if (Math.abs(px[i] - 5) + Math.abs(px[i + 1] - 7) + Math.abs(px[i + 2] - 15) > 24) lit++;
      return { webgl: true, width: w, height: h, lit: lit / (w * h) };
    },
    // The colour drawn at a CSS pixel of the 3D canvas, [r, g, b].
    pixelAt: (x, y) => {
      if (!renderer) return null;
      const gl = renderer.getContext();
      const box = canvas.getBoundingClientRect();
      const sx = Math.round((x * gl.drawingBufferWidth) / box.width);
      const sy = Math.round(gl.drawingBufferHeight - 1 - (y * gl.drawingBufferHeight) / box.height);
      const px = new Uint8Array(4);
      gl.readPixels(sx, sy, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
      return [px[0], px[1], px[2]];
    },
  };

  selectPlan(0);
  resize();
  // The layout may still change after this script (a headless window takes its size late):
  // size the drawing buffers again whenever the scene's box changes.
  if (window.ResizeObserver) new ResizeObserver(() => resize()).observe(canvas.parentElement);
  const settle = () => { resize(); window.kesslerView.ready = true; };
  if (document.readyState === 'complete') settle(); else window.addEventListener('load', settle);
})();
