// An unknown function close to a built-in (`sinn` for `sin`) is reported at the call, with
// "did you mean `sin`?".

model_dsl::model! {
    pub model Pendulum {
        params { g, l }
        states { phi, omega }

        der(phi) == omega;
        l * der(omega) == -g * sinn(phi);
    }
}

fn main() {}
