// Several errors of one model, from the parser and from the checks, are all reported in one
// build: a missing `;`, a duplicate state, an undefined name, `der()` of an input and a bad
// `speed`.

model_dsl::model! {
    pub model Car {
        params { m, Cf, is }
        speed vx;
        states { vy, r, vy }
        inputs { delta_H }

        let delta_w = delta_H / is
        der(r) == -r * yaw_damping;
        m * der(vy) == Cf * delta_w + der(delta_H);
    }
}

fn main() {}
