// Shared by doac's live page and its mission review page: the plan view,
// the capture gallery and the pose probability bars. Plain browser
// JavaScript, no libraries, nothing fetched from the network.
'use strict';

const DOAC_POSES = ['front', 'front-left', 'left', 'back-left', 'back', 'back-right', 'right',
  'front-right'];

function doacEsc(s) {
  return String(s === undefined || s === null ? '' : s).replace(/[&<>"']/g,
    c => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

function doacFixed(v, digits) {
  return typeof v === 'number' && isFinite(v) ? v.toFixed(digits) : '–';
}

// Eight bars, one per pose in canonical order; left/right (the flanks used
// for re-identification) in green.
function doacProbBars(probs) {
  const el = document.createElement('div');
  el.className = 'probs';
  if (!probs) {
    el.textContent = 'no pose probabilities';
    return el;
  }
  for (const p of DOAC_POSES) {
    const v = Math.max(0, Math.min(1, Number(probs[p]) || 0));
    const bar = document.createElement('span');
    bar.className = 'bar' + (p === 'left' || p === 'right' ? ' flank' : '');
    bar.title = p + ' ' + (100 * v).toFixed(0) + ' %';
    const fill = document.createElement('i');
    fill.style.height = (100 * v).toFixed(0) + '%';
    bar.appendChild(fill);
    el.appendChild(bar);
  }
  return el;
}

// The individual a capture belongs to and the flank it shows.
function doacIndividual(c) {
  if (c.individual) return String(c.individual);
  return c.track_id !== undefined && c.track_id >= 0 ? 'id' + c.track_id : 'untracked';
}
function doacFlank(c) {
  if (c.flank) return String(c.flank);
  return c.pose === 'left' || c.pose === 'right' ? c.pose : 'other';
}

// Fills `root` with the captures grouped by individual, then flank.
// imageUrl(name, capture) gives the URL of one of the capture's image files.
function doacGallery(root, captures, imageUrl) {
  root.textContent = '';
  if (!captures.length) {
    root.innerHTML = '<p class="muted">No captures yet.</p>';
    return;
  }
  const groups = new Map();
  for (const c of captures) {
    const who = doacIndividual(c);
    if (!groups.has(who)) groups.set(who, new Map());
    const flanks = groups.get(who);
    const f = doacFlank(c);
    if (!flanks.has(f)) flanks.set(f, []);
    flanks.get(f).push(c);
  }
  for (const [who, flanks] of groups) {
    const sec = document.createElement('section');
    sec.className = 'individual';
    sec.dataset.individual = who;
    sec.innerHTML = '<h3>' + doacEsc(who) + '</h3>';
    for (const [flank, list] of flanks) {
      const row = document.createElement('div');
      row.className = 'flank-row';
      row.dataset.flank = flank;
      row.innerHTML = '<h4>' + doacEsc(flank) + ' (' + list.length + ')</h4>';
      for (const c of list) row.appendChild(doacCaptureCard(c, imageUrl));
      sec.appendChild(row);
    }
    root.appendChild(sec);
  }
}

function doacCaptureCard(c, imageUrl) {
  const card = document.createElement('figure');
  card.className = 'capture';
  card.dataset.frame = c.frame;
  const files = c.files || {};
  const name = files.crop || files.frame;
  if (name) {
    const img = document.createElement('img');
    img.alt = 'capture at frame ' + c.frame;
    img.src = imageUrl(name, c);
    let retries = 0;
    img.onerror = () => {  // a live capture may still be on its way to disk
      const u = imageUrl(name, c);
      if (u.startsWith('data:') || retries++ >= 5) return;
      setTimeout(() => { img.src = u + (u.includes('?') ? '&' : '?') + 'r=' + retries; }, 800);
    };
    if (files.frame) {
      const a = document.createElement('a');
      a.href = imageUrl(files.frame, c);
      a.target = '_blank';
      a.appendChild(img);
      card.appendChild(a);
    } else {
      card.appendChild(img);
    }
  }
  const q = c.quality;
  const quality = q === undefined || q === null ? '–' :
    (typeof q === 'object' ? doacFixed(q.score, 2) : doacFixed(q, 2));
  const cap = document.createElement('figcaption');
  cap.innerHTML = '<b>frame ' + doacEsc(c.frame) + '</b> · ' + doacFixed(c.time_s, 1) + ' s<br>' +
    'pose <b>' + doacEsc(c.pose || '–') + '</b> · conf ' + doacFixed(c.conf, 2) + '<br>' +
    'reason <span class="reason">' + doacEsc(c.reason) + '</span><br>' +
    'quality <span class="quality">' + doacEsc(quality) + '</span>' +
    (c.box ? ' · ' + doacFixed(c.box.w, 0) + '×' + doacFixed(c.box.h, 0) + ' px' : '');
  card.appendChild(cap);
  card.appendChild(doacProbBars(c.probabilities));
  return card;
}

// Draws the plan view: north up, metres. plan = {track: [[n, e], ...],
// drone: {n, e, yaw} | null, animals: [{n, e, track, id?, state?, flanks?,
// heading_deg?, target?}], pins: [{n, e, index,
// track, animal: {n, e}}]}. A scale bar and a north arrow are always drawn.
function doacPlan(canvas, plan) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth || 400, h = canvas.clientHeight || 400;
  canvas.width = w * dpr;
  canvas.height = h * dpr;
  const g = canvas.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = '#17201a';
  g.fillRect(0, 0, w, h);
  const pts = [];
  for (const p of plan.track || []) pts.push(p);
  if (plan.drone) pts.push([plan.drone.n, plan.drone.e]);
  for (const a of plan.animals || []) pts.push([a.n, a.e]);
  for (const p of plan.pins || []) {
    pts.push([p.n, p.e]);
    if (p.animal) pts.push([p.animal.n, p.animal.e]);
  }
  if (!pts.length) pts.push([0, 0]);
  let n0 = Infinity, n1 = -Infinity, e0 = Infinity, e1 = -Infinity;
  for (const [n, e] of pts) {
    n0 = Math.min(n0, n); n1 = Math.max(n1, n); e0 = Math.min(e0, e); e1 = Math.max(e1, e);
  }
  const span = Math.max(20, n1 - n0, e1 - e0) * 1.15;
  const scale = Math.min(w, h) / span;  // px per metre
  const cn = (n0 + n1) / 2, ce = (e0 + e1) / 2;
  const X = e => w / 2 + (e - ce) * scale, Y = n => h / 2 - (n - cn) * scale;

  // Metre grid at the scale bar's step.
  const step = doacNiceStep(span / 5);
  g.strokeStyle = '#26332a';
  g.lineWidth = 1;
  for (let e = Math.ceil((ce - w / 2 / scale) / step) * step; X(e) < w; e += step) {
    g.beginPath(); g.moveTo(X(e), 0); g.lineTo(X(e), h); g.stroke();
  }
  for (let n = Math.ceil((cn - h / 2 / scale) / step) * step; Y(n) > 0; n += step) {
    g.beginPath(); g.moveTo(0, Y(n)); g.lineTo(w, Y(n)); g.stroke();
  }
  const track = plan.track || [];
  if (track.length) {
    g.strokeStyle = '#6fb7ff';
    g.lineWidth = 2;
    g.beginPath();
    track.forEach(([n, e], i) => (i ? g.lineTo(X(e), Y(n)) : g.moveTo(X(e), Y(n))));
    g.stroke();
  }
  // Animals: the herd roster's individuals ({id, state, flanks, heading_deg,
  // target}) where the mission keeps one, else the target's estimates.
  for (const a of plan.animals || []) {
    const x = X(a.e), y = Y(a.n);
    g.fillStyle = a.state === 'done' ? '#5fd07a' : a.state === 'cooling_down' ? '#8a8f8a'
                                                                               : '#f0c040';
    g.beginPath(); g.arc(x, y, a.target ? 7 : 5, 0, 2 * Math.PI); g.fill();
    if (typeof a.heading_deg === 'number') {
      const r = a.heading_deg * Math.PI / 180;
      g.strokeStyle = g.fillStyle;
      g.lineWidth = 2;
      g.beginPath(); g.moveTo(x, y); g.lineTo(x + 12 * Math.sin(r), y - 12 * Math.cos(r)); g.stroke();
    }
    g.fillStyle = '#e8e8e8';
    g.font = '11px sans-serif';
    let label = a.id !== undefined ? '#' + a.id : a.track >= 0 ? 'id' + a.track : '';
    if (a.flanks && a.flanks.length) {
      label += ' ' + a.flanks.map(f => f === 'left' ? 'L' : f === 'right' ? 'R' : f).join('');
    }
    if (label) g.fillText(label, x + 7, y - 6);
  }
  for (const p of plan.pins || []) {
    const x = X(p.e), y = Y(p.n);
    if (p.animal) {
      g.strokeStyle = '#ff6b9a';
      g.setLineDash([3, 3]);
      g.beginPath(); g.moveTo(x, y); g.lineTo(X(p.animal.e), Y(p.animal.n)); g.stroke();
      g.setLineDash([]);
    }
    g.fillStyle = '#ff6b9a';
    g.beginPath();
    g.moveTo(x, y); g.lineTo(x - 6, y - 14); g.lineTo(x + 6, y - 14); g.closePath();
    g.fill();
    g.fillStyle = '#fff';
    g.font = 'bold 10px sans-serif';
    g.fillText(String(p.index), x - 3, y - 16);
  }
  if (plan.drone) {
    const x = X(plan.drone.e), y = Y(plan.drone.n), yaw = plan.drone.yaw || 0;
    g.save();
    g.translate(x, y);
    g.rotate(yaw);  // 0 = north (up), clockwise
    g.fillStyle = '#ffffff';
    g.beginPath(); g.moveTo(0, -10); g.lineTo(7, 8); g.lineTo(0, 4); g.lineTo(-7, 8);
    g.closePath(); g.fill();
    g.restore();
  }
  // Scale bar, bottom left.
  const bar = step * scale;
  g.fillStyle = '#e8e8e8';
  g.fillRect(12, h - 18, bar, 4);
  g.fillRect(12, h - 24, 2, 10);
  g.fillRect(12 + bar - 2, h - 24, 2, 10);
  g.font = '12px sans-serif';
  g.fillText(step + ' m', 16 + bar, h - 13);
  // North arrow, top right.
  g.save();
  g.translate(w - 24, 30);
  g.fillStyle = '#e8e8e8';
  g.beginPath(); g.moveTo(0, -16); g.lineTo(8, 8); g.lineTo(0, 3); g.lineTo(-8, 8);
  g.closePath(); g.fill();
  g.font = 'bold 12px sans-serif';
  g.fillText('N', -4, 22);
  g.restore();
  canvas.dataset.scaleMetres = String(step);
}

// 1, 2 or 5 times a power of ten, at least `v`.
function doacNiceStep(v) {
  const p = Math.pow(10, Math.floor(Math.log10(Math.max(v, 1e-3))));
  for (const m of [1, 2, 5, 10]) if (m * p >= v) return m * p;
  return 10 * p;
}
