// The Boxwood viewer: Leaflet's CRS.Simple over the tile pyramid of one view
// (zoom z: 256·2^z pixels square, tile y down), a scene and view picker, and
// the service's live stats. State lives in the URL hash so a view can be shared:
// #scene=city&view=default&z=3&x=128&y=128 (x, y: the centre in zoom-0 pixels).
(function () {
  'use strict';
  const TILE = 256;
  const bounds = L.latLngBounds([[-TILE, 0], [0, TILE]]);  // lat = -y, lng = x
  const map = L.map('map', { crs: L.CRS.Simple, minZoom: 0, maxZoom: 0, zoomSnap: 1,
                             attributionControl: false, maxBounds: bounds.pad(0.5) });
  const sceneSelect = document.getElementById('scene');
  const viewSelect = document.getElementById('view');
  const status = document.getElementById('status');
  const where = document.getElementById('where');
  const stats = document.querySelector('#stats tbody');
  // What the end-to-end test reads.
  const state = window.boxwood = { map: map, layer: null, scene: null, generation: null,
                                   loaded: 0, errors: 0, maxZoomLoaded: -1, chart: null,
                                   tileTimes: 0 };

  // The live chart: the scene's working set (resident MB, hit rate of the
  // last interval) as the stats arrive, and each rendered tile's render time
  // (the tile's Server-Timing header, through the Resource Timing API).
  const started = performance.now();
  const seconds = () => (performance.now() - started) / 1000;
  const POINTS = 300;  // per series, the oldest dropped first
  function push(series, point) {
    series.data.push(point);
    if (series.data.length > POINTS) series.data.shift();
  }
  if (window.Chart) {
    state.chart = new Chart(document.getElementById('chart'), {
      type: 'line',
      data: { datasets: [
        { label: 'resident (MB)', data: [], yAxisID: 'mb', borderColor: '#2b6cb0', pointRadius: 0 },
        { label: 'hit rate (%)', data: [], yAxisID: 'pct', borderColor: '#2f855a', pointRadius: 0 },
        { label: 'tile render (ms)', data: [], yAxisID: 'ms', borderColor: '#c05621',
          showLine: false, pointRadius: 2 } ] },
      options: { animation: false, parsing: false, maintainAspectRatio: false,
                 scales: { x: { type: 'linear', title: { display: true, text: 's' } },
                           mb: { type: 'linear', position: 'left', beginAtZero: true },
                           pct: { type: 'linear', position: 'right', min: 0, max: 100,
                                  grid: { drawOnChartArea: false } },
                           ms: { type: 'logarithmic', position: 'right',
                                 grid: { drawOnChartArea: false } } },
                 plugins: { legend: { labels: { boxWidth: 10, font: { size: 10 } } } } } });
    new PerformanceObserver(function (list) {
      for (const e of list.getEntries()) {
        if (!e.name.includes('/tiles/')) continue;
        const render = (e.serverTiming || []).find(t => t.name === 'render');
        if (!render) continue;
        push(state.chart.data.datasets[2], { x: seconds(), y: Math.max(render.duration, 0.01) });
        state.tileTimes++;
      }
      state.chart.update('none');
    }).observe({ type: 'resource', buffered: true });
  }
  let lastCache = null;  // the previous stats' counters, for the interval's hit rate
  function chartStats(cache) {
    if (!state.chart) return;
    const t = seconds(), sets = state.chart.data.datasets;
    push(sets[0], { x: t, y: cache.resident_bytes / 1048576 });
    if (lastCache) {
      const hits = cache.hits - lastCache.hits, misses = cache.misses - lastCache.misses;
      if (hits + misses > 0) push(sets[1], { x: t, y: 100 * hits / (hits + misses) });
    }
    lastCache = cache;
    state.chart.update('none');
  }

  function readHash() {
    const out = {};
    for (const part of location.hash.replace(/^#/, '').split('&')) {
      const [k, v] = part.split('=');
      if (k) out[decodeURIComponent(k)] = decodeURIComponent(v || '');
    }
    return out;
  }

  function writeHash() {
    if (!state.scene) return;
    const c = map.getCenter();
    location.replace('#scene=' + encodeURIComponent(state.scene.name) +
                     '&view=' + encodeURIComponent(viewSelect.value) + '&z=' + map.getZoom() +
                     '&x=' + c.lng.toFixed(6) + '&y=' + (-c.lat).toFixed(6));
  }

  async function getJSON(url) {
    const r = await fetch(url, { cache: 'no-store' });
    if (!r.ok) throw new Error(url + ': ' + r.status);
    return r.json();
  }

  function showLayer(view, centre, zoom) {
    if (state.layer) map.removeLayer(state.layer);
    const s = state.scene;
    const url = '/api/scenes/' + encodeURIComponent(s.name) + '/views/' +
                encodeURIComponent(view) + '/tiles/{z}/{x}/{y}.png';
    const layer = L.tileLayer(url, { tileSize: TILE, noWrap: true, bounds: bounds, minZoom: 0,
                                     maxZoom: s.max_zoom, maxNativeZoom: s.max_zoom,
                                     keepBuffer: 1, updateWhenZooming: false });
    layer.on('tileload', function (e) {
      state.loaded++;
      state.maxZoomLoaded = Math.max(state.maxZoomLoaded, e.coords.z);
      status.textContent = state.loaded + ' tiles loaded, ' + state.errors + ' failed';
    });
    // A busy server answers 503 with Retry-After: try such a tile again a few
    // times, later each time, before counting it as failed.
    layer.on('tileerror', function (e) {
      const tries = e.tile.boxwoodTries = (e.tile.boxwoodTries || 0) + 1;
      if (tries <= 6) {
        const src = e.tile.src;
        setTimeout(function () { e.tile.src = src; }, 400 * tries);  // the spec reloads on assignment
        return;
      }
      state.errors++;
      status.textContent = state.loaded + ' tiles loaded, ' + state.errors + ' failed';
    });
    state.layer = layer.addTo(map);
    map.setMaxZoom(s.max_zoom);
    map.setView(centre || [-TILE / 2, TILE / 2], zoom === undefined ? 1 : zoom);
  }

  async function openScene(name, view, centre, zoom) {
    const s = await getJSON('/api/scenes/' + encodeURIComponent(name));
    state.scene = s;
    state.generation = s.generation;
    viewSelect.innerHTML = '';
    for (const v of s.views) viewSelect.add(new Option(v.name, v.name));
    if (view && s.views.some(v => v.name === view)) viewSelect.value = view;
    showLayer(viewSelect.value, centre, zoom);
  }

  function row(name, value) {
    const tr = document.createElement('tr');
    tr.innerHTML = '<td></td><td></td>';
    tr.children[0].textContent = name;
    tr.children[1].textContent = value;
    stats.appendChild(tr);
  }

  function mb(bytes) { return (bytes / 1048576).toFixed(2) + ' MB'; }

  async function refresh() {
    try {
      const st = await getJSON('/api/stats');
      const sc = state.scene && st.scenes[state.scene.name];
      stats.innerHTML = '';
      row('renders', st.renders);
      row('render time', st.time_s.toFixed(2) + ' s');
      row('primary rays', st.rays.primary);
      row('box tests', st.box_tests);
      row('in flight / queued', st.renders_in_flight + ' / ' + st.renders_queued);
      row('tile cache hits', st.tile_cache.hits);
      row('tile cache misses', st.tile_cache.misses);
      row('tile cache', mb(st.tile_cache.bytes) + ' of ' + mb(st.tile_cache.budget_bytes));
      if (sc) {
        chartStats(sc.cache);
        row('nodes stored', sc.nodes.stored);
        row('terminals instanced', sc.nodes.terminal_instanced);
        row('working set resident', mb(sc.cache.resident_bytes));
        row('working set peak', mb(sc.cache.peak_bytes));
        row('working set hits', sc.cache.hits);
        row('working set misses', sc.cache.misses);
        row('generation', sc.generation);
        // An edit bumps the generation: fetch the tiles again (they revalidate).
        if (state.layer && sc.generation !== state.generation) {
          state.generation = sc.generation;
          state.layer.redraw();
        }
      }
    } catch (e) {
      status.textContent = 'stats: ' + e.message;
    }
  }

  map.on('moveend', function () {
    const c = map.getCenter();
    where.textContent = 'zoom ' + map.getZoom() + ', centre (' + c.lng.toFixed(3) + ', ' +
                        (-c.lat).toFixed(3) + ')';
    writeHash();
  });
  sceneSelect.addEventListener('change', () => {
    lastCache = null;
    openScene(sceneSelect.value);
  });
  viewSelect.addEventListener('change', () => showLayer(viewSelect.value, map.getCenter(),
                                                        map.getZoom()));

  (async function start() {
    try {
      const list = await getJSON('/api/scenes');
      for (const s of list.scenes) sceneSelect.add(new Option(s.name, s.name));
      const h = readHash();
      const name = list.scenes.some(s => s.name === h.scene) ? h.scene : list.scenes[0].name;
      sceneSelect.value = name;
      const centre = isFinite(h.x) && isFinite(h.y) ? [-Number(h.y), Number(h.x)] : null;
      await openScene(name, h.view, centre, isFinite(h.z) ? Number(h.z) : undefined);
      refresh();
      setInterval(refresh, 2000);
    } catch (e) {
      status.textContent = 'cannot start: ' + e.message;
    }
  })();
})();
