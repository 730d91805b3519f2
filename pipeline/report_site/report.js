// flue report: the page's behaviour. Everything it shows comes from data.js
// (window.FLUE_REPORT, written by `flue report`); the wall's tiles from wall/.
// window.FLUE_REPORT_VIEW exposes the viewer and the selection to selftest.js.
(function () {
  'use strict';
  var R = window.FLUE_REPORT;
  var $ = function (id) { return document.getElementById(id); };
  var view = window.FLUE_REPORT_VIEW = {
    viewer: null, layers: 0, tilesLoaded: 0, selected: null, target: null, select: select
  };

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
  function num(x, digits) { return (typeof x === 'number' && isFinite(x)) ? x.toFixed(digits) : '—'; }
  function date(unixS) {
    if (!unixS) return '—';
    return new Date(unixS * 1000).toISOString().slice(0, 16).replace('T', ' ') + ' UTC';
  }
  function sizeText(d) {
    return d.box ? num(d.width_m * 100, 0) + ' × ' + num(d.height_m * 100, 0) + ' cm' : 'point';
  }
  function problemList(problems, className) {
    if (!problems || !problems.length) return null;
    return el('ul', { className: className || 'problems' },
      problems.map(function (p) { return el('li', { text: p }); }));
  }
  var byId = {};
  R.defects.forEach(function (d) { byId[d.id] = d; });

  // Header, problems, footer.
  $('title').textContent = 'Chimney inspection report: ' + R.title;
  $('subtitle').textContent = 'Project ' + R.project + ' · written ' + date(R.created_unix_s) +
    ' · flue ' + R.flue_version + ' · ' + R.defects.length + ' defect(s)';
  if (R.problems.length) {
    $('problems').appendChild(el('h2', { text: 'What this report lacks' }));
    $('problems').appendChild(problemList(R.problems));
  }
  $('footer').textContent = 'Written by flue ' + R.flue_version + ' on ' + date(R.created_unix_s) +
    ' from ' + R.project + '.';

  // ---- The wall viewer ----------------------------------------------------
  var wall = R.wall, fullW = 0, levelScale = 1, metresPerPx = 0;
  function vp(xFull) { return xFull / fullW; }  // full-resolution pixels to viewport units
  function radiusAt(v) { return wall.radius_m + wall.taper * v; }

  function noWall(text) {
    $('viewer-controls').hidden = true;
    var w = $('viewer');
    w.setAttribute('role', 'note');
    w.setAttribute('aria-label', 'No wall');
    w.className = 'missing';
    w.appendChild(el('p', { text: text }));
  }

  // Made once the page is filled, so that its layout (and the viewer's size)
  // no longer changes under the first view.
  function setUpViewer() {
    if (!wall || !wall.layers) {
      noWall(wall ? 'The wall has no Deep Zoom layers: no wall to show.'
        : 'This project names no wall, so none is shown: ' +
          (R.problems.filter(function (p) { return /wall/.test(p); })[0] || 'run flue unwrap and flue project --wall DIR.'));
    } else {
      fullW = wall.width_px;
      metresPerPx = wall.mm_per_px / 1000;
      levelScale = wall.mm_per_px / wall.carried_mm_per_px;
      var sources = [], names = [];
      ['colour', 'deviation'].forEach(function (name) {
        var l = wall.layers[name];
        if (!l) return;
        names.push(name);
        // Given inline: file:// pages cannot fetch the .dzi, but tiles load as images.
        sources.push({
          tileSource: { Image: {
            xmlns: 'http://schemas.microsoft.com/deepzoom/2008', Url: l.url, Format: l.format,
            Overlap: String(l.overlap), TileSize: String(l.tile_px),
            Size: { Width: String(l.width), Height: String(l.height) } } },
          opacity: name === 'deviation' && wall.layers.colour ? 0 : 1,
          preload: true  // loaded while transparent, so that the opacity slider shows it at once
        });
      });
      view.layers = sources.length;
      view.names = names;
      var viewer = view.viewer = OpenSeadragon({
        id: 'viewer', prefixUrl: '', tileSources: sources, drawer: 'canvas',
        showNavigationControl: false, showNavigator: false, crossOriginPolicy: false,
        gestureSettingsMouse: { clickToZoom: false }, maxZoomPixelRatio: 4,
        visibilityRatio: 0.5, animationTime: 0.6, preserveImageSizeOnResize: true
      });
      viewer.addHandler('tile-loaded', function () { view.tilesLoaded++; });
      viewer.addHandler('tile-load-failed', function (e) {
        window.FLUE_ERRORS.push('tile failed to load: ' + (e.message || '') + ' ' + (e.tile && e.tile.getUrl ? e.tile.getUrl() : ''));
      });
      var opacity = $('opacity');
      if (!(wall.layers.colour && wall.layers.deviation)) opacity.disabled = true;
      opacity.addEventListener('input', function () {
        $('opacity-value').textContent = opacity.value + ' %';
        var i = names.indexOf('deviation');
        if (i >= 0 && viewer.world.getItemAt(i)) viewer.world.getItemAt(i).setOpacity(opacity.value / 100);
      });
      if (wall.legend) $('legend').appendChild(el('img', { src: wall.legend, alt:
        'Depth deviation colours from −' + wall.deviation_range_mm + ' mm to +' + wall.deviation_range_mm + ' mm (deeper is warmer)' }));
      viewer.addHandler('open', addMarks);
      viewer.addHandler('update-viewport', drawGrid);
      viewer.addHandler('resize', drawGrid);
      $('grid').addEventListener('change', drawGrid);
      $('marks').addEventListener('change', function () {
        document.querySelectorAll('.mark').forEach(function (m) { m.hidden = !$('marks').checked; });
      });
      new OpenSeadragon.MouseTracker({
        element: viewer.element,
        moveHandler: function (e) { showCursor(viewer.viewport.pointFromPixel(e.position)); }
      });
    }
  }

  function addMarks() {
    var viewer = view.viewer;
    R.defects.forEach(function (d) {
      if (!d.on_wall) return;
      var mark = el('button', {
        id: 'mark-' + d.id, className: 'mark severity-' + d.severity + (d.box ? ' box' : ' point'),
        'aria-label': 'Defect ' + d.id + ': ' + d.category + ', severity ' + d.severity,
        title: 'Defect ' + d.id + ': ' + d.category + ' (severity ' + d.severity + ')'
      });
      var loc = d.box ? new OpenSeadragon.Rect(vp(d.px[0]), vp(d.px[1]), vp(d.px[2]), vp(d.px[3]))
        : new OpenSeadragon.Point(vp(d.px[0]), vp(d.px[1]));
      viewer.addOverlay({ element: mark, location: loc,
        placement: d.box ? OpenSeadragon.Placement.TOP_LEFT : OpenSeadragon.Placement.CENTER });
      new OpenSeadragon.MouseTracker({ element: mark,
        clickHandler: function () { select(d.id, 'wall'); } });
      mark.addEventListener('keydown', function (e) {
        if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); select(d.id, 'wall'); }
      });
    });
    drawGrid();
  }

  function showCursor(p) {
    var x = p.x * fullW, y = p.y * fullW;
    if (x < 0 || y < 0 || x >= wall.width_px || y >= wall.height_px) { $('cursor').textContent = ''; return; }
    var u = wall.u_min_m + x * metresPerPx, v = wall.v_max_m - y * metresPerPx;
    var theta = ((u / radiusAt(v)) * 180 / Math.PI) % 360;
    if (theta < 0) theta += 360;
    $('cursor').textContent = 'u ' + num(u, 2) + ' m · v ' + num(v, 2) + ' m · θ ' + num(theta, 1) +
      '° · height ' + num(v, 2) + ' m';
  }

  // A round step (1, 2 or 5 x 10^k) near `approx`.
  function niceStep(approx) {
    var p = Math.pow(10, Math.floor(Math.log10(approx))), f = approx / p;
    return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
  }

  // The height and angle grid, and the scale bar, for the current view.
  function drawGrid() {
    var viewer = view.viewer;
    if (!viewer || !viewer.world.getItemCount()) return;
    var canvas = $('grid-canvas'), box = viewer.element.getBoundingClientRect();
    canvas.width = box.width; canvas.height = box.height;
    canvas.style.width = box.width + 'px'; canvas.style.height = box.height + 'px';
    var g = canvas.getContext('2d');
    g.clearRect(0, 0, canvas.width, canvas.height);
    var pxPerVp = viewer.viewport.deltaPixelsFromPoints(new OpenSeadragon.Point(1, 0), true).x;
    var pxPerMetre = pxPerVp / (fullW * metresPerPx);
    var bar = niceStep(120 / pxPerMetre);
    $('scale-bar-line').style.width = Math.round(bar * pxPerMetre) + 'px';
    $('scale-bar-text').textContent = bar >= 1 ? bar + ' m' : Math.round(bar * 1000) / 10 + ' cm';
    if (!$('grid').checked) return;
    var screen = function (xFull, yFull) {
      return viewer.viewport.pixelFromPoint(new OpenSeadragon.Point(vp(xFull), vp(yFull)), true);
    };
    g.strokeStyle = 'rgba(255,255,255,0.55)'; g.fillStyle = '#fff'; g.lineWidth = 1;
    g.font = '12px sans-serif'; g.shadowColor = '#000'; g.shadowBlur = 2;
    var vStep = niceStep(80 / pxPerMetre);
    for (var v = Math.ceil(wall.v_min_m / vStep) * vStep; v <= wall.v_max_m; v += vStep) {
      var y = screen(0, (wall.v_max_m - v) / metresPerPx).y;
      g.beginPath(); g.moveTo(0, y); g.lineTo(canvas.width, y); g.stroke();
      g.fillText(num(v, vStep < 1 ? 1 : 0) + ' m', 4, y - 3);
    }
    var rMean = radiusAt((wall.v_min_m + wall.v_max_m) / 2);
    var degStep = [5, 10, 15, 30, 45, 90].filter(function (s) {
      return s * Math.PI / 180 * rMean * pxPerMetre >= 70;
    })[0] || 90;
    var uMax = wall.u_min_m + wall.width_px * metresPerPx;
    for (var k = Math.floor(wall.u_min_m / (rMean * degStep * Math.PI / 180)) - 1;
      k * degStep * Math.PI / 180 * rMean <= uMax * 1.1 + 1; ++k) {
      var t = k * degStep * Math.PI / 180, first = true, label = null;
      g.beginPath();
      for (var i = 0; i <= 16; ++i) {
        var vv = wall.v_min_m + (wall.v_max_m - wall.v_min_m) * i / 16;
        var p = screen((t * radiusAt(vv) - wall.u_min_m) / metresPerPx, (wall.v_max_m - vv) / metresPerPx);
        if (first) { g.moveTo(p.x, p.y); first = false; } else g.lineTo(p.x, p.y);
        if (p.y >= 0 && (label === null || p.y < label.y)) label = p;
      }
      g.stroke();
      var deg = ((k * degStep) % 360 + 360) % 360;
      if (label && label.x > 0 && label.x < canvas.width) g.fillText(deg + '°', label.x + 3, Math.max(label.y, 0) + 14);
    }
  }

  // ---- Selection, detail, table -------------------------------------------
  function targetRect(d) {
    var margin = 0.3 / metresPerPx;
    var w = Math.max(d.px[2], 1) + 2 * margin, h = Math.max(d.px[3], 1) + 2 * margin;
    return new OpenSeadragon.Rect(vp(d.px[0] - (w - d.px[2]) / 2), vp(d.px[1] - (h - d.px[3]) / 2), vp(w), vp(h));
  }

  function select(id, from) {
    var d = byId[id];
    if (!d) return;
    view.selected = id;
    document.querySelectorAll('#defect-table tbody tr').forEach(function (tr) {
      var on = Number(tr.dataset.id) === id;
      tr.classList.toggle('selected', on);
      tr.setAttribute('aria-selected', on ? 'true' : 'false');
      if (on && from === 'wall') tr.scrollIntoView({ block: 'nearest' });
    });
    document.querySelectorAll('.mark').forEach(function (m) {
      m.classList.toggle('selected', m.id === 'mark-' + id);
    });
    if (view.viewer && d.on_wall && from !== 'wall') {
      var r = targetRect(d);
      view.target = r.getCenter();
      view.viewer.viewport.fitBounds(r);
    }
    showDetail(d);
  }

  function figure(src, alt, caption) {
    return el('figure', {}, [el('img', { src: src, alt: alt, loading: 'lazy' }), el('figcaption', { text: caption })]);
  }

  function showDetail(d) {
    var body = $('detail-body');
    body.textContent = '';
    $('detail-heading').textContent = 'Defect ' + d.id + ': ' + d.category.replace(/_/g, ' ');
    var rows = [['Category', d.category.replace(/_/g, ' ')], ['Severity', d.severity + ' of 5'],
      ['Size', sizeText(d)],
      ['Depth', d.depth_mm !== undefined ? num(d.depth_mm, 1) + ' mm behind the fitted wall' : '—'],
      ['Note', d.note || '—'],
      ['Position', 'u ' + num(d.u_m, 3) + ' m, v ' + num(d.v_m, 3) + ' m' +
        (d.theta_deg !== undefined ? ', θ ' + num(d.theta_deg, 1) + '°' : '')],
      ['Height', num(d.v_m, 2) + ' m above the wall\'s base'],
      ['Marked', date(d.created_unix_s)]];
    if (d.inspection_image) rows.push(['Inspection view', d.inspection_image]);
    body.appendChild(el('dl', {}, [].concat.apply([], rows.map(function (r) {
      return [el('dt', { text: r[0] }), el('dd', { text: r[1] })];
    }))));
    body.appendChild(problemList(d.problems) || el('span'));
    var figures = el('div', { className: 'figures' });
    if (d.crop) figures.appendChild(figure(d.crop, 'The wall round defect ' + d.id, 'The wall (unwrapped), defect outlined'));
    else figures.appendChild(el('p', { className: 'missing', text: d.on_wall ? 'No wall image to crop.' : 'No crop: the defect lies outside the wall.' }));
    (d.views || []).forEach(function (v) {
      figures.appendChild(figure(v.file, 'Source image ' + v.image + ' round defect ' + d.id,
        v.image + ': ' + num(v.angle_deg, 0) + '° off the normal, ' + num(v.distance_m, 2) + ' m away'));
    });
    if (d.on_wall && (!d.views || !d.views.length))
      figures.appendChild(el('p', { className: 'missing', text: 'No source image crop: ' +
        ((d.problems || []).filter(function (p) { return /image/.test(p); })[0] || 'none found') }));
    body.appendChild(figures);
  }

  var sortKey = 'id', sortUp = true;
  function sortValue(d, key) {
    if (key === 'size') return d.box ? d.width_m * d.height_m : 0;
    var v = d[key];
    return v === undefined ? -Infinity : v;
  }

  function fillTable() {
    var cat = $('filter-category').value, sev = Number($('filter-severity').value);
    var text = $('filter-text').value.trim().toLowerCase();
    var shown = R.defects.filter(function (d) {
      return (!cat || d.category === cat) && d.severity >= sev &&
        (!text || (d.note + ' ' + d.category).toLowerCase().indexOf(text) >= 0);
    }).sort(function (a, b) {
      var x = sortValue(a, sortKey), y = sortValue(b, sortKey);
      var c = typeof x === 'string' ? x.localeCompare(y) : x - y;
      return sortUp ? c : -c;
    });
    var tbody = document.querySelector('#defect-table tbody');
    tbody.textContent = '';
    shown.forEach(function (d) {
      var note = el('td', {}, [document.createTextNode(d.note || '')]);
      if (d.problems.length) note.appendChild(problemList(d.problems, 'row-problems'));
      var tr = el('tr', { tabindex: '0', 'data-id': String(d.id), 'aria-selected': 'false',
        className: d.on_wall ? '' : 'off-wall' }, [
        el('td', { text: String(d.id) }), el('td', { text: d.category.replace(/_/g, ' ') }),
        el('td', { className: 'severity-' + d.severity, text: String(d.severity) }),
        el('td', { text: sizeText(d) }),
        el('td', { text: d.depth_mm !== undefined ? num(d.depth_mm, 1) + ' mm' : '—' }),
        el('td', { text: num(d.v_m, 2) + ' m' }),
        el('td', { text: d.theta_deg !== undefined ? num(d.theta_deg, 1) + '°' : '—' }), note]);
      if (d.id === view.selected) { tr.classList.add('selected'); tr.setAttribute('aria-selected', 'true'); }
      tr.addEventListener('click', function () { select(d.id, 'table'); });
      tr.addEventListener('keydown', function (e) {
        if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); select(d.id, 'table'); }
      });
      tbody.appendChild(tr);
    });
    $('filter-count').textContent = shown.length + ' of ' + R.defects.length + ' shown';
    document.querySelectorAll('#defect-table th button').forEach(function (b) {
      var on = b.dataset.key === sortKey;
      b.parentNode.setAttribute('aria-sort', on ? (sortUp ? 'ascending' : 'descending') : 'none');
    });
  }

  var categories = {};
  R.defects.forEach(function (d) { categories[d.category] = true; });
  Object.keys(categories).sort().forEach(function (c) {
    $('filter-category').appendChild(el('option', { value: c, text: c.replace(/_/g, ' ') }));
  });
  ['filter-category', 'filter-severity', 'filter-text'].forEach(function (id) {
    $(id).addEventListener('input', fillTable);
  });
  document.querySelectorAll('#defect-table th button').forEach(function (b) {
    b.addEventListener('click', function () {
      if (sortKey === b.dataset.key) sortUp = !sortUp; else { sortKey = b.dataset.key; sortUp = true; }
      fillTable();
    });
  });
  fillTable();
  if (!R.defects.length) $('detail-body').textContent = 'The project has no defects.';

  // ---- Flight, reconstruction, coverage, mission ---------------------------
  (function flight() {
    var f = R.flight, c = R.coverage, body = $('flight-body');
    var list = [];
    if (f.flight) {
      list.push(['Flight', f.flight.cameras + ' camera(s), ' + f.flight.frames + ' frames over ' +
        num(f.flight.duration_s, 1) + ' s, ' + f.flight.poses + ' poses']);
      if (f.flight.start_unix_s) list.push(['Flown', date(f.flight.start_unix_s)]);
    } else {
      list.push(['Flight', f.flight_problem]);
    }
    var rec = f.reconstruction || {};
    if (rec.ate_m) list.push(['Trajectory accuracy', 'ATE ' + num(rec.ate_m.refined * 1000, 1) +
      ' mm refined (onboard ' + num(rec.ate_m.onboard * 1000, 1) + ' mm), ' + rec.ate_m.metric]);
    if (rec.observations) list.push(['Reprojection', num(rec.observations.inlier_rms_px, 2) +
      ' px RMS over ' + rec.observations.used + ' observations (' + rec.observations.outliers + ' outliers)']);
    if (!rec.ate_m && !rec.observations) list.push(['Trajectory accuracy', 'no figures recorded (no flue fast summary.json beside the poses)']);
    if (wall) list.push(['Wall', num(wall.width_px * wall.mm_per_px / 1000, 2) + ' × ' +
      num(wall.height_px * wall.mm_per_px / 1000, 2) + ' m at ' + wall.mm_per_px + ' mm/px; shown to ' +
      num(wall.carried_mm_per_px, 1) + ' mm/px; radius ' + num(wall.radius_m, 3) + ' m']);
    Object.keys(f.inputs || {}).forEach(function (k) {
      list.push(['Input: ' + k, f.inputs[k].path + (f.inputs[k].exists ? '' : ' (missing)')]);
    });
    body.appendChild(el('dl', {}, [].concat.apply([], list.map(function (r) {
      return [el('dt', { text: r[0] }), el('dd', { text: r[1] })];
    }))));
    if (c.image) {
      body.appendChild(figure(c.image, 'Coverage map of the unwrapped wall',
        'Coverage: ' + num(c.seen_fraction * 100, 1) + ' % of the wall seen, ' +
        num(c.masked_fraction * 100, 1) + ' % without wall. ' + c.legend));
    } else {
      body.appendChild(el('p', { className: 'missing', text: 'No coverage map: ' + c.problem }));
    }
    if (f.jobs.length) {
      body.appendChild(el('table', {}, [el('caption', { text: 'Jobs the project records' }),
        el('thead', {}, [el('tr', {}, ['Job', 'Kind', 'Status', 'Started', 'Stages'].map(function (h) {
          return el('th', { scope: 'col', text: h });
        }))]),
        el('tbody', {}, f.jobs.map(function (j) {
          return el('tr', {}, [String(j.id), j.kind, j.status, date(j.started_unix_s),
            j.stages.map(function (s) { return s.name + ' ' + s.status; }).join(', ')].map(function (t) {
            return el('td', { text: t });
          }));
        }))]));
    }
  })();

  (function mission() {
    var m = R.mission, body = $('mission-body');
    if (m.problem) { body.appendChild(el('p', { className: 'missing', text: m.problem })); return; }
    body.appendChild(el('p', { text: m.poses.length + ' inspection pose(s), ' + num(m.flight_time_s, 0) +
      ' s of flight (' + m.method + (m.optimal ? ', optimal order' : '') + '), ' + m.standoff_m +
      ' m from the wall, ' + m.hover_s + ' s hover each. ' }, [
      el('a', { href: m.files[0], text: 'QGroundControl plan' })]));
    body.appendChild(el('table', {}, [el('caption', { text: 'Visiting order (chimney frame: z up the axis)' }),
      el('thead', {}, [el('tr', {}, ['Order', 'Defect', 'x m', 'y m', 'z m', 'Heading'].map(function (h) {
        return el('th', { scope: 'col', text: h });
      }))]),
      el('tbody', {}, m.poses.map(function (p, i) {
        return el('tr', {}, [String(i + 1), String(p.defect_id), num(p.position_m[0], 2), num(p.position_m[1], 2),
          num(p.position_m[2], 2), num(p.yaw_rad * 180 / Math.PI, 0) + '°'].map(function (t) {
          return el('td', { text: t });
        }));
      }))]));
  })();
  setUpViewer();
})();
