// Entry point: the routes of the single page app.
import { route, start } from './router.js';
import * as runs from './runs.js';
import * as run from './run.js';
import * as newRun from './new-run.js';
import * as sweeps from './sweeps.js';
import * as sweepNew from './sweep-new.js';
import * as sweep from './sweep.js';
import * as presets from './presets.js';

route('/runs', runs.page);
route('/runs/:id', run.page);
route('/new', newRun.page);
route('/sweeps', sweeps.page);
route('/sweeps/new', sweepNew.page);
route('/sweeps/:id', sweep.page);
route('/presets', presets.page);

// the skip link moves focus to the main landmark (a hash link would be read as a route)
document.getElementById('skip').addEventListener('click', (e) => {
  e.preventDefault();
  const h1 = document.querySelector('#main h1');
  (h1 ?? document.getElementById('main')).focus();
});

start(document.getElementById('main'), (path) => {
  for (const a of document.querySelectorAll('[data-nav]')) {
    const nav = a.getAttribute('data-nav');
    const active = path === nav || (nav !== '/new' && path.startsWith(`${nav}/`));
    if (active) a.setAttribute('aria-current', 'page');
    else a.removeAttribute('aria-current');
  }
});
