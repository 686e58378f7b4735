// The trajeto page's strings (see catalogue.js).

export default {
};
