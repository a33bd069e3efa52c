// Run the page's script against a fake canvas and DOM: every draw path executes without an exception.
const fs = require('fs');
const html = fs.readFileSync(process.argv[2], 'utf8');
const data = html.match(/<script type='application\/json' id='data'>(.*?)<\/script>/s)[1];
const script = html.match(/<script>(.*?)<\/script>/s)[1];
const calls = {lineTo: 0, fillRect: 0};
const ctx = new Proxy({}, {get: (o, k) => (k in o ? o[k] : (...a) => { if (k in calls) calls[k]++; }), set: (o, k, v) => { o[k] = v; return true; }});
const handlers = {};
const cv = {clientWidth: 1200, style: {}, getContext: () => ctx, addEventListener: (n, f) => handlers[n] = f};
global.document = {getElementById: id => id === 'data' ? {textContent: data} : cv};
global.window = {addEventListener: () => {}};
global.devicePixelRatio = 1;
eval(script);
const full = calls.lineTo;
handlers.wheel({preventDefault() {}, deltaY: -1, offsetX: 600});
for (let i = 0; i < 40; i++) handlers.wheel({preventDefault() {}, deltaY: -1, offsetX: 600});
handlers.mousedown({offsetX: 600}); handlers.mousemove({offsetX: 300});
handlers.dblclick();
if (full === 0 || calls.fillRect === 0) { console.error('nothing drawn'); process.exit(1); }
console.log('ok: lines drawn', full, 'fills', calls.fillRect);
