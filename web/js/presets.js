// #/presets: every preset with its description, what it extends, and the source of each value.
import * as api from './api.js';
import { h, errorBox, pageHeading, loading } from './dom.js';
import { href } from './router.js';

export const page = {
  title: 'Presets',
  async mount(el) {
    el.append(
      pageHeading('Presets'),
      h('p', { class: 'lead' }, 'Insects and kinematics from the papers. Each value of a preset names its source; a run overrides any of them.'),
      loading(),
    );
    let presets;
    try {
      presets = await api.presets();
    } catch (e) {
      el.querySelector('.loading')?.remove();
      el.append(errorBox(e, 'The presets could not be loaded'));
      return;
    }
    el.querySelector('.loading')?.remove();
    const toc = h(
      'nav',
      { class: 'toc', 'aria-label': 'Presets on this page' },
      h('ul', null, presets.map((p) => h('li', null, h('a', { href: '#', onclick: (e) => jump(e, p.id) }, p.id)))),
    );
    const list = h(
      'div',
      { class: 'preset-list' },
      presets.map((p) => {
        const sources = Object.entries(p.sources ?? {});
        return h(
          'article',
          { class: 'card preset', id: `preset-${p.id}`, 'data-preset': p.id, 'aria-labelledby': `preset-${p.id}-h` },
          h('h2', { id: `preset-${p.id}-h`, tabindex: '-1' }, p.name, ' ', h('code', { class: 'preset-id' }, p.id)),
          p.extends ? h('p', { class: 'muted' }, 'Extends ', h('a', { href: '#', onclick: (e) => jump(e, p.extends) }, p.extends), '.') : null,
          h('p', null, p.description),
          h(
            'p',
            { class: 'actions' },
            h('a', { class: 'button', href: href('/new', { preset: p.id }), 'data-new-run': p.id }, 'New run from this preset'),
            h('a', { class: 'button secondary', href: href('/runs', { preset: p.id }) }, 'Runs of this preset'),
          ),
          sources.length
            ? h(
                'details',
                { class: 'sources' },
                h('summary', null, `Sources (${sources.length})`),
                h(
                  'table',
                  { class: 'data sources-table' },
                  h('caption', { class: 'visually-hidden' }, `Sources of the values of ${p.id}`),
                  h('thead', null, h('tr', null, h('th', { scope: 'col' }, 'Value'), h('th', { scope: 'col' }, 'Source'))),
                  h(
                    'tbody',
                    null,
                    sources.map(([ptr, src]) => h('tr', null, h('th', { scope: 'row' }, h('code', null, ptr)), h('td', null, src))),
                  ),
                ),
              )
            : h('p', { class: 'muted' }, 'No sources given.'),
        );
      }),
    );
    el.append(toc, list);
  },
};

function jump(e, id) {
  e.preventDefault();
  const target = document.getElementById(`preset-${id}-h`);
  if (target) {
    target.scrollIntoView({ block: 'start' });
    target.focus({ preventScroll: true });
  }
}
