// flue report, print version: the wall's overview and the key figures on the
// first page, then one page per defect with its crops. Headless Chromium
// prints it into report.pdf (`flue report --pdf`).
(function () {
  'use strict';
  var R = window.FLUE_REPORT, pages = document.getElementById('pages');
  function el(tag, attrs, children) {
    var e = document.createElement(tag);
    Object.keys(attrs || {}).forEach(function (k) {
      if (k === 'text') e.textContent = attrs[k];
      else if (k === 'className') e.className = attrs[k];
      else e.setAttribute(k, attrs[k]);
    });
    (children || []).forEach(function (c) { if (c) e.appendChild(c); });
    return e;
  }
  function num(x, d) { return (typeof x === 'number' && isFinite(x)) ? x.toFixed(d) : '—'; }
  function date(s) { return s ? new Date(s * 1000).toISOString().slice(0, 16).replace('T', ' ') + ' UTC' : '—'; }
  function dl(rows) {
    return el('dl', {}, [].concat.apply([], rows.map(function (r) {
      return [el('dt', { text: r[0] }), el('dd', { text: r[1] })];
    })));
  }
  function problems(list) {
    return list && list.length ? el('ul', { className: 'problems' }, list.map(function (p) { return el('li', { text: p }); })) : null;
  }

  var w = R.wall, first = el('section', { className: 'page' });
  first.appendChild(el('h1', { text: 'Chimney inspection report: ' + R.title }));
  first.appendChild(el('p', { text: 'Project ' + R.project + ' · written ' + date(R.created_unix_s) +
    ' · flue ' + R.flue_version + ' · ' + R.defects.length + ' defect(s)' }));
  first.appendChild(problems(R.problems) || el('span'));
  if (w && w.overview) {
    var box = el('div', { className: 'overview' }, [el('img', { src: w.overview, alt: 'The unwrapped wall' })]);
    R.defects.forEach(function (d) {
      if (!d.on_wall) return;
      var m = el('div', { className: 'pmark' + (d.box ? ' box' : '') }, [el('span', { text: String(d.id) })]);
      m.style.left = (100 * d.px[0] / w.width_px) + '%';
      m.style.top = (100 * d.px[1] / w.height_px) + '%';
      if (d.box) { m.style.width = (100 * d.px[2] / w.width_px) + '%'; m.style.height = (100 * d.px[3] / w.height_px) + '%'; }
      box.appendChild(m);
    });
    first.appendChild(box);
    first.appendChild(el('p', { text: 'The unwrapped wall, ' + num(w.width_px * w.mm_per_px / 1000, 2) + ' m round × ' +
      num(w.height_px * w.mm_per_px / 1000, 2) + ' m high (left to right: counter-clockwise seen from above; top: the top of the wall).' }));
  } else {
    first.appendChild(el('p', { className: 'missing', text: 'No wall to show: the project names none.' }));
  }
  var m = R.mission, f = R.flight, c = R.coverage, rows = [];
  rows.push(['Reinspection', m.problem ? m.problem : m.poses.length + ' pose(s), ' + num(m.flight_time_s, 0) +
    ' s of flight, order ' + m.poses.map(function (p) { return p.defect_id; }).join(' → ')]);
  rows.push(['Flight', f.flight ? f.flight.frames + ' frames over ' + num(f.flight.duration_s, 1) + ' s' : f.flight_problem]);
  rows.push(['Coverage', c.image ? num(c.seen_fraction * 100, 1) + ' % of the wall seen' : c.problem]);
  var rec = f.reconstruction || {};
  if (rec.ate_m) rows.push(['Trajectory accuracy', 'ATE ' + num(rec.ate_m.refined * 1000, 1) + ' mm']);
  first.appendChild(dl(rows));
  pages.appendChild(first);

  R.defects.forEach(function (d) {
    var page = el('section', { className: 'page' });
    page.appendChild(el('h2', { text: 'Defect ' + d.id + ': ' + d.category.replace(/_/g, ' ') + ', severity ' + d.severity }));
    page.appendChild(dl([
      ['Size', d.box ? num(d.width_m * 100, 0) + ' × ' + num(d.height_m * 100, 0) + ' cm' : 'point'],
      ['Depth', d.depth_mm !== undefined ? num(d.depth_mm, 1) + ' mm behind the fitted wall' : '—'],
      ['Position', 'u ' + num(d.u_m, 3) + ' m, v ' + num(d.v_m, 3) + ' m' + (d.theta_deg !== undefined ? ', θ ' + num(d.theta_deg, 1) + '°' : '') +
        ', height ' + num(d.v_m, 2) + ' m'],
      ['Note', d.note || '—'], ['Marked', date(d.created_unix_s)]]));
    page.appendChild(problems(d.problems) || el('span'));
    var crops = el('div', { className: 'crops' });
    if (d.crop) crops.appendChild(el('figure', {}, [el('img', { src: d.crop, alt: 'The wall round defect ' + d.id }),
      el('figcaption', { text: 'The unwrapped wall, the defect outlined' })]));
    else crops.appendChild(el('p', { className: 'missing', text: d.on_wall ? 'No wall image to crop.' : 'No crop: the defect lies outside the wall.' }));
    (d.views || []).forEach(function (v) {
      crops.appendChild(el('figure', {}, [el('img', { src: v.file, alt: 'Source image ' + v.image }),
        el('figcaption', { text: v.image + ', ' + num(v.angle_deg, 0) + '° off the normal, ' + num(v.distance_m, 2) + ' m' })]));
    });
    page.appendChild(crops);
    pages.appendChild(page);
  });
})();
